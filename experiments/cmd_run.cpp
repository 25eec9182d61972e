// brickyard run: every point of an experiment's sweep through the simulator, and the result files.
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "core/sim_time.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/config.hpp"
#include "experiments/mpi_points.hpp"
#include "experiments/progress.hpp"
#include "experiments/results.hpp"
#include "experiments/runner.hpp"
#include "experiments/table1.hpp"

namespace brickyard {

namespace {

// A signal handler can only set a flag of static storage: this one, read by the run's stop callback. It is reset
// at the start of every run and the previous handler is restored at its end.
volatile std::sig_atomic_t interrupt_flag = 0;
extern "C" void on_sigint(int) { interrupt_flag = 1; }

// Installs on_sigint for the scope of a run; a second Ctrl-C gets the default action (SA_RESETHAND).
class SigintGuard {
 public:
  SigintGuard() {
    interrupt_flag = 0;
    struct sigaction action {};
    action.sa_handler = on_sigint;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &previous_);
  }
  ~SigintGuard() { sigaction(SIGINT, &previous_, nullptr); }
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;
  [[nodiscard]] bool interrupted() const { return interrupt_flag != 0; }

 private:
  struct sigaction previous_ {};
};

std::string value_text(const Json& v) { return v.is_string() ? v.get<std::string>() : describe(v); }

std::string params_line(const Json& params) {
  std::string out;
  for (const auto& [k, v] : params.items()) out += (out.empty() ? "" : ", ") + k + "=" + value_text(v);
  return out.empty() ? "(no sweep)" : out;
}

void print_summary_table(const RunRecord& record, std::ostream& out) {
  std::vector<std::string> headers{"#"};
  for (const auto& axis : record.experiment.sweep) headers.push_back(axis.key);
  for (const char* h :
       {"max render ms", "min render ms", "frame ms", "redundancy", "jobs/frame", "frames", "events", "wall s"}) {
    headers.emplace_back(h);
  }
  TextTable table(headers);
  for (std::size_t i = 0; i < record.points.size(); ++i) {
    if (!record.results[i].finished) continue;
    const RunMetrics& m = record.results[i].result.metrics;
    std::vector<std::string> row{std::to_string(i)};
    for (const auto& axis : record.experiment.sweep) row.push_back(value_text(record.points[i].params[axis.key]));
    row.push_back(fixed(m.mean_max_render_ms, 2));
    row.push_back(fixed(m.mean_min_render_ms, 2));
    row.push_back(fixed(m.mean_frame_ms, 2));
    row.push_back(fixed(m.redundancy, 3));
    row.push_back(fixed(m.jobs_per_frame, 1));
    row.push_back(std::to_string(m.frames));
    row.push_back(std::to_string(m.events));
    row.push_back(fixed(m.sim_wall_s, 3));
    table.add_row(std::move(row));
  }
  table.print(out);
}

}  // namespace

int cmd_run(int argc, char** argv) {
  po::options_description options("options", 120, 60);
  // One option per line reads better than what the formatter makes of the chain.
  // clang-format off
  options.add_options()
      ("file", po::value<std::string>(), "the experiment file (JSON; keys in experiments/README.md)")
      ("set", po::value<std::vector<std::string>>()->composing(),
       "KEY=VALUE[,VALUE...]: override a key, or sweep it when given several values (repeatable)")
      ("frames", po::value<std::int64_t>(), "shorthand for --set camera.frames=N")
      ("out", po::value<std::string>(), "write summary.json, frames.csv and config.json into this directory")
      ("force", "let --out overwrite an earlier result")
      ("threads", po::value<std::int64_t>()->default_value(2), "points run on up to this many threads")
      ("json", "print the summary as one JSON document on stdout");
  // clang-format on
  po::positional_options_description positional;
  positional.add("file", 1);
  const CommandSpec spec{"run",
                         "FILE [--set KEY=VALUE[,VALUE...]]... [--frames N] [--out DIR] [--force] "
                         "[--threads N] [--json]",
                         "Runs every point of the experiment's sweep (keys cross) through the simulator and prints a "
                         "table on stderr, or the summary on stdout with --json."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, &positional, argc, argv, vm)) return 0;

  if (vm.count("file") == 0) throw InputError("brickyard run: expected an experiment FILE (see brickyard run --help)");
  Experiment experiment = load_experiment(vm["file"].as<std::string>());
  if (vm.count("set") != 0) {
    for (const auto& text : vm["set"].as<std::vector<std::string>>()) apply_set(experiment, parse_set_option(text));
  }
  if (vm.count("frames") != 0) {
    const std::int64_t frames = option_int(vm, "frames", 1, 100'000'000);
    apply_set(experiment, SetOption{"camera.frames", {Json(frames)}});
  }
  const int threads = static_cast<int>(option_int(vm, "threads", 1, 1024));
  const bool json = vm.count("json") != 0;
  const std::string out_dir = vm.count("out") != 0 ? vm["out"].as<std::string>() : "";
  const std::vector<Point> points = expand_points(experiment);
  // The experiment file and the traces it replays are inputs: no result file may replace them, even with --force.
  std::vector<std::string> inputs{vm["file"].as<std::string>()};
  for (const Point& p : points) {
    if (!p.config.costs.trace_path.empty()) inputs.push_back(p.config.costs.trace_path);
    if (!p.config.costs.reference_path.empty()) inputs.push_back(p.config.costs.reference_path);
  }
  if (vm.count("out") != 0) check_out_dir(out_dir, vm.count("force") != 0, inputs);  // "" too: it is refused
  std::vector<std::string> command_line{"brickyard"};
  for (int i = 0; i < argc; ++i) command_line.emplace_back(argv[i]);

  // Under mpirun every rank reads and checks the same input above; rank 0 alone draws, writes and prints.
  std::optional<MpiSession> mpi;
  if (launched_as_mpi_rank()) mpi.emplace();
  const bool root = !mpi || mpi->rank() == 0;
  const int ranks = mpi ? mpi->size() : 1;

  const bool tty = isatty(STDERR_FILENO) != 0;
  ProgressBar bar(tty && root);
  SigintGuard sigint;
  RunnerOptions run;
  run.threads = threads;
  run.keep_frames = !out_dir.empty();
  run.stop_requested = [&] { return sigint.interrupted(); };
  run.on_progress = [&](std::int64_t done, std::int64_t total) { bar.update(done, total); };
  std::size_t finished = 0;
  const std::size_t mine = mpi ? points_of_rank(points.size(), mpi->rank(), mpi->size()).size() : points.size();
  const std::string rank_note = mpi ? " on rank " + std::to_string(mpi->rank()) : "";
  run.on_point_done = [&](std::size_t i, const RunResult& r) {
    ++finished;
    if (tty) return;
    std::cerr << "point " << i << " done (" << finished << "/" << mine << rank_note
              << "): " << params_line(points[i].params) << ": max render " << fixed(r.metrics.mean_max_render_ms, 2)
              << " ms, frame " << fixed(r.metrics.mean_frame_ms, 2) << " ms, " << fixed(r.metrics.sim_wall_s, 3) << " s"
              << std::endl;
  };
  const auto run_all = [&] {
    try {
      return mpi ? run_points_mpi(points, run, *mpi) : run_points(points, run);
    } catch (const SimTimeOverflow& e) {
      throw InputError(experiment.source + ": " + e.what() +
                       "; check the cost coefficients (costs.alpha, beta, gamma), the network (cluster.network) and "
                       "the effects' parameters");
    }
  };
  std::vector<PointResult> results;
  if (!mpi) {
    results = run_all();
  } else {
    // Under mpirun an error on one rank would leave the others waiting for its results: print it and end the job.
    try {
      results = run_all();
    } catch (const std::exception& e) {
      mpi->abort(report_error("run", e));
    }
  }
  bar.finish();
  if (!root) return sigint.interrupted() ? 130 : 0;

  for (std::size_t i = 0; i < results.size(); ++i) {
    if (!results[i].finished || results[i].result.listing2.converged) continue;
    std::cerr << "note: point " << i << " (" << params_line(points[i].params)
              << "): Listing 2: " << describe(results[i].result.listing2) << std::endl;
  }
  RunRecord record{experiment, points, results, command_line, threads, ranks, sigint.interrupted()};
  const Json summary = summary_json(record);
  if (!out_dir.empty()) write_results(out_dir, record, summary, vm.count("force") != 0);
  if (json) {
    print_json(summary);
  } else {
    std::cerr << "experiment " << experiment.name << ": " << points.size() << " points\n";
    print_summary_table(record, std::cerr);
    if (summary.contains("comparison")) {
      std::cerr << '\n';
      print_table1(summary["comparison"], std::cerr);
    }
    if (summary.contains("fidelity")) {
      std::cerr
          << "\nrung                         points  |err| mean  |err| max  job median  job p95  ratio err  sim s\n";
      for (const Json& r : summary["fidelity"]["rungs"]) {
        const auto pct = [&](const char* key) {
          return r.contains(key) ? fixed(100 * r[key].get<double>(), 1) + "%" : std::string("-");
        };
        std::cerr << std::left << std::setw(29) << r["rung"].get<std::string>() << std::right << std::setw(6)
                  << r["points"].get<std::int64_t>() << std::setw(12) << pct("mean_abs_error_vs_reference")
                  << std::setw(11) << pct("max_abs_error_vs_reference") << std::setw(12) << pct("job_error_median")
                  << std::setw(9) << pct("job_error_p95") << std::setw(11) << pct("table1_ratio_error") << std::setw(7)
                  << fixed(r["sim_wall_s"].get<double>(), 2) << "\n";
      }
    }
    if (!out_dir.empty()) std::cerr << "results in " << out_dir << "/ (summary.json, frames.csv, config.json)\n";
  }
  if (record.interrupted) {
    std::size_t kept = 0;
    for (const auto& r : results) kept += r.finished ? 1 : 0;
    std::cerr << "interrupted: " << kept << " of " << points.size() << " points finished and kept" << std::endl;
    return 130;
  }
  return 0;
}

}  // namespace brickyard
