// brickyard: the command line. Dispatches to a subcommand and turns bad input into one line on stderr, exit 2.
#include <array>
#include <exception>
#include <iostream>
#include <string>
#include <string_view>

#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/version.hpp"
#if BRICKYARD_HAVE_SIMGRID
#include "sim/simgrid/simgrid_replay.hpp"
#endif

namespace {

struct Subcommand {
  std::string_view name;
  int (*run)(int, char**);
  std::string_view summary;
};

constexpr std::array kSubcommands{
    Subcommand{"run", brickyard::cmd_run, "run a JSON experiment: every point of its sweep through the simulator"},
    Subcommand{"distribute", brickyard::cmd_distribute, "distribute bricks over devices (Listings 1-2, Eq. 1, 3)"},
    Subcommand{"schedule", brickyard::cmd_schedule, "schedule jobs on the devices that hold them (Sec. 5.2)"},
    Subcommand{"camera-path", brickyard::cmd_camera_path, "the camera path of Sec. 6"},
    Subcommand{"trace", brickyard::cmd_trace, "GPU: measure per-job render costs along the camera path"},
    Subcommand{"render-frame", brickyard::cmd_render_frame, "render one composited frame to a PNG (GPU or CPU)"},
    Subcommand{"render", brickyard::cmd_render, "render an experiment for real under mpirun and check the prediction"},
    Subcommand{"calibrate", brickyard::cmd_calibrate, "fit a cost rung to a trace"},
    Subcommand{"trace-stats", brickyard::cmd_trace_stats, "the regime of a trace: brick spread, split cost, overhead"},
    Subcommand{"trace-encode", brickyard::cmd_trace_encode,
               "rewrite a trace with another cost encoding (log8: 1 byte)"},
    Subcommand{"step-error", brickyard::cmd_step_error, "the ray step against image error and render time (CPU)"},
};

std::string names() {
  std::string out;
  for (const auto& s : kSubcommands) out += (out.empty() ? "" : ", ") + std::string(s.name);
  return out;
}

void usage(std::ostream& out) {
  out << "usage: brickyard <subcommand> [options]    (brickyard <subcommand> --help for its options)\n\n"
         "brickyard predicts how a distributed GPU volume renderer balances its load when bricks are stored on\n"
         "several GPUs (Frey & Ertl, EGPGV 2011). --json prints one JSON document on stdout; everything else goes\n"
         "to stderr. Bad input is one line on stderr and exit code 2.\n\nsubcommands:\n";
  for (const auto& s : kSubcommands) {
    out << "  " << s.name << std::string(14 - s.name.size(), ' ') << s.summary << '\n';
  }
  out << "\n  --help        this text\n  --version     the brickyard version\n";
}

}  // namespace

int main(int argc, char** argv) {
#if BRICKYARD_HAVE_SIMGRID
  brickyard::register_frame_replayer(brickyard::make_simgrid_replayer);  // cluster.network.model = simgrid
#endif
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string_view first = argv[1];
  if (first == "--help" || first == "-h" || first == "help") {
    usage(std::cout);
    return 0;
  }
  if (first == "--version") {
    std::cout << "brickyard " << brickyard::version() << '\n';
    return 0;
  }
  for (const auto& s : kSubcommands) {
    if (s.name != first) continue;
    try {
      return s.run(argc - 1, argv + 1);
    } catch (const std::exception& e) {
      return brickyard::report_error(first, e);
    }
  }
  brickyard::print_error_line("brickyard: expected a subcommand (one of " + names() + "), got '" + std::string(first) +
                              "'");
  return 2;
}
