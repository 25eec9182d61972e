// brickyard render: the real distributed render of an experiment's scene, one MPI rank per device, with the
// simulator's prediction of the same run from the job times it measured (experiments/render_loop.hpp,
// experiments/render_prediction.hpp).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/config.hpp"
#include "experiments/mpi_points.hpp"
#include "experiments/render_loop.hpp"
#include "experiments/render_options.hpp"
#include "experiments/results.hpp"

#if BRICKYARD_HAVE_MPI
#include <mpi.h>
#endif

namespace brickyard {

namespace {

std::string png_name(std::int32_t frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame-%05d.png", static_cast<int>(frame));
  return buf;
}

// Shortest text that reads back as the same double; empty for NaN or infinity.
std::string number(double v) {
  if (!std::isfinite(v)) return "";
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, ec == std::errc() ? end : buffer);
}

constexpr const char* kCsvHeader =
    "frame,frame_ms,predicted_frame_ms,frame_error,max_render_ms,predicted_max_render_ms,min_render_ms,schedule_ms,"
    "composite_ms,receive_wait_ms,times_wait_ms,jobs,splits,merges,schedule_hash";

// One frames.csv row; the predicted columns empty until the prediction exists.
std::string csv_row(const RenderFrameResult& r, const FrameRecord* predicted) {
  std::vector<std::string> cells{std::to_string(r.frame), number(r.frame_ms)};
  cells.push_back(predicted != nullptr ? number(predicted->frame_ms) : "");
  cells.push_back(predicted != nullptr ? number((predicted->frame_ms - r.frame_ms) / r.frame_ms) : "");
  cells.push_back(number(r.max_render_ms));
  cells.push_back(predicted != nullptr ? number(predicted->max_render_ms) : "");
  for (const double v : {r.min_render_ms, r.schedule_ms, r.composite_ms, r.receive_wait_ms, r.times_wait_ms}) {
    cells.push_back(number(v));
  }
  for (const std::int32_t v : {r.jobs, r.splits, r.merges}) cells.push_back(std::to_string(v));
  cells.push_back(hash_text(r.schedule_hash));
  for (const double ms : r.device_render_ms) cells.push_back(number(ms));
  for (const double ms : r.device_span_ms) cells.push_back(number(ms));
  if (r.device_span_ms.empty()) cells.resize(cells.size() + r.device_render_ms.size());  // known at the run's end
  std::string line;
  for (const std::string& c : cells) line.append(line.empty() ? "" : ",").append(c);
  return line + "\n";
}

std::string csv_header(int devices) {
  std::string h = kCsvHeader;
  for (int d = 0; d < devices; ++d) h += ",render_ms_d" + std::to_string(d);
  for (int d = 0; d < devices; ++d) h += ",span_ms_d" + std::to_string(d);
  return h + "\n";
}

struct Agreement {
  int code{0};
  std::string message;
};

// Every rank's outcome of a phase: the first failing rank's line is printed (by it alone), and every rank gets its
// exit code, so that no rank waits in a collective for one that gave up.
int agree(const Agreement& mine, int rank, int ranks) {
  std::vector<int> codes(static_cast<std::size_t>(ranks), mine.code);
#if BRICKYARD_HAVE_MPI
  if (ranks > 1) MPI_Allgather(&mine.code, 1, MPI_INT, codes.data(), 1, MPI_INT, MPI_COMM_WORLD);
#endif
  for (int d = 0; d < ranks; ++d) {
    if (codes[static_cast<std::size_t>(d)] == 0) continue;
    if (d == rank) print_error_line(mine.message);
    return codes[static_cast<std::size_t>(d)];
  }
  return 0;
}

// Bad input (exit 2) or an internal error (exit 1), as report_error tells them apart.
Agreement failure(const std::exception& e, const std::string& prefix) {
  const bool input =
      dynamic_cast<const InputError*>(&e) != nullptr || dynamic_cast<const std::invalid_argument*>(&e) != nullptr;
  return {input ? 2 : 1, prefix + e.what()};
}

struct Comparison {
  double mean_abs_error{0}, max_abs_error{0};
  bool schedules_match{true};  // the replay's per-device render times are the measured ones, frame by frame
};

Comparison compare(const std::vector<RenderFrameResult>& measured, const RunResult& predicted) {
  Comparison c;
  for (std::size_t f = 0; f < measured.size(); ++f) {
    const RenderFrameResult& m = measured[f];
    const FrameRecord& p = predicted.frames.at(f);
    const double e = std::abs(p.frame_ms - m.frame_ms) / m.frame_ms;
    c.mean_abs_error += e / static_cast<double>(measured.size());
    c.max_abs_error = std::max(c.max_abs_error, e);
    for (std::size_t d = 0; d < m.device_render_ms.size(); ++d) {
      // Each job's time is rounded to whole nanoseconds in the replay.
      if (std::abs(p.device_render_ms[d] - m.device_render_ms[d]) > 1e-6 * static_cast<double>(m.jobs) + 1e-9) {
        c.schedules_match = false;
      }
    }
  }
  return c;
}

}  // namespace

int cmd_render(int argc, char** argv) {
  po::options_description options("options", 120, 60);
  // clang-format off
  options.add_options()
      ("file", po::value<std::string>(), "the experiment file (JSON; one point; its \"render\" section says how)")
      ("set", po::value<std::vector<std::string>>()->composing(), "KEY=VALUE: override a key (repeatable; one value), render.KEY too")
      ("frames", po::value<std::int64_t>(), "shorthand for --set camera.frames=N")
      ("out", po::value<std::string>(),
       "write summary.json, frames.csv (row by row as frames finish), config.json and the render.png_frames as "
       "frame-NNNNN.png into this directory")
      ("force", "let --out overwrite an earlier result")
      ("json", "print the summary as one JSON document on stdout")
      ("inject-fault", po::value<std::string>(),
       "RANK:FRAME:error|kill|hash: for tests, make RANK fail (an exception), die (SIGKILL) or plan another "
       "schedule (from other estimates: the schedule hash check then ends the run; two ranks or more) at the start of "
       "FRAME");
  // clang-format on
  po::positional_options_description positional;
  positional.add("file", 1);
  const CommandSpec spec{
      "render", "FILE [--set KEY=VALUE]... [--frames N] [--out DIR] [--force] [--json]   (under mpirun -np D)",
      "Renders the experiment's scene for real, one MPI rank per device (cluster.devices = D): each rank holds only "
      "its bricks (generated, or read from render.volume_file), all ranks compute the same schedule from the last "
      "frame's measured job times, render their jobs (on their GPU, else with the CPU reference raycaster) and send "
      "the sub-images to the compositing rank; then the simulator predicts the same run from the measured job times, "
      "and the summary compares both."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, &positional, argc, argv, vm)) return 0;

  std::optional<MpiSession> mpi;
  if (launched_as_mpi_rank()) {
    // Open MPI calls sched_yield() in every MPI call that finds nothing to do once ranks outnumber cores; between
    // two jobs (a send posted, transfers progressed) that handed the core away for a scheduling round each time:
    // on 3 ranks of the 2-core machine a rank's jobs spanned 132 ms of wall time for 51 ms of rendering. Waiting
    // here sleeps instead (render_loop.cpp). An explicit setting of the parameter wins.
    setenv("OMPI_MCA_mpi_yield_when_idle", "0", 0);
    mpi.emplace();
  }
  const int rank = mpi ? mpi->rank() : 0;
  const int ranks = mpi ? mpi->size() : 1;

  // Phase 1, on every rank alike: the input, the devices, the output directory (on the compositing rank).
  std::optional<Experiment> experiment;
  std::vector<Point> points;
  RenderSetup setup;
  std::string out_dir;
  const bool force = vm.count("force") != 0;
  Agreement checked;
  try {
    if (vm.count("file") == 0) throw InputError("brickyard render: expected an experiment FILE (see --help)");
    const std::string file = vm["file"].as<std::string>();
    const Json doc = read_json_file(file, file);
    experiment = parse_experiment(doc, file, std::filesystem::path(file).parent_path().string());
    std::vector<RenderSet> render_sets;  // --set render.KEY=VALUE: the render section, applied after the file's
    if (vm.count("set") != 0) {
      for (const auto& text : vm["set"].as<std::vector<std::string>>()) {
        const SetOption set = parse_set_option(text, true);
        if (set.values.size() != 1)
          throw InputError("--set " + set.key + ": expected one value (render runs one point)");
        if (set.key.starts_with("render.")) {
          render_sets.push_back({set.key.substr(7), set.values.front()});
        } else {
          apply_set(*experiment, set);
        }
      }
    }
    if (vm.count("frames") != 0) {
      apply_set(*experiment, SetOption{"camera.frames", {Json(option_int(vm, "frames", 1, 100'000'000))}, "--frames"});
    }
    if (!experiment->sweep.empty()) {
      throw InputError(file + ": /sweep: expected no sweep (render runs one point), got " +
                       std::to_string(experiment->sweep.size()) + " swept keys");
    }
    points = expand_points(*experiment);
    setup.config = points.at(0).config;
    if (doc.contains("render")) {
      setup.options = read_render_options(doc["render"], JsonWhere(file) / "render",
                                          std::filesystem::path(file).parent_path().string());
    }
    apply_render_sets(setup.options, render_sets);
    const int devices = setup.config.cluster.devices;
    if (devices != ranks) {
      throw InputError(file + ": /cluster/devices: expected " + std::to_string(ranks) + " (the ranks " +
                       (mpi ? "mpirun started; one rank per device"
                            : "of a run without mpirun: start it with mpirun -np " + std::to_string(devices)) +
                       "), got " + std::to_string(devices));
    }
    try {
      check_renderable(setup.config, ranks);
    } catch (const std::invalid_argument& e) {
      throw InputError(file + ": " + e.what());
    }
    if (!setup.options.volume_file.empty()) {
      const bool from_set = std::any_of(render_sets.begin(), render_sets.end(),
                                        [](const RenderSet& s) { return s.key == "volume_file"; });
      try {
        (void)open_render_volume(setup.options, setup.config.scene);
      } catch (const std::invalid_argument& e) {
        // "/render/volume_file: expected …": named as the user gave it, in the file or by --set.
        const std::string what = e.what();
        throw InputError(from_set ? "--set render.volume_file" + what.substr(what.find(':')) : file + ": " + what);
      }
    }
    for (std::size_t i = 0; i < setup.options.png_frames.size(); ++i) {
      if (setup.options.png_frames[i] >= setup.config.camera.frames) {
        throw InputError(file + ": /render/png_frames/" + std::to_string(i) +
                         ": expected a frame below camera.frames (" + std::to_string(setup.config.camera.frames) +
                         "), got " + std::to_string(setup.options.png_frames[i]));
      }
    }
    if (vm.count("inject-fault") != 0) {
      const std::string text = vm["inject-fault"].as<std::string>();
      RenderFault fault;
      char kind_text[16] = {};
      int used = 0;
      const int fields = std::sscanf(text.c_str(), "%d:%d:%15[a-z]%n", &fault.rank, &fault.frame, kind_text, &used);
      const std::string kind = kind_text;
      if (fields != 3 || static_cast<std::size_t>(used) != text.size() ||
          (kind != "error" && kind != "kill" && kind != "hash") || fault.rank < 0 || fault.frame < 0) {
        throw InputError("--inject-fault: expected RANK:FRAME:error, RANK:FRAME:kill or RANK:FRAME:hash, got '" + text +
                         "'");
      }
      if (fault.rank >= ranks || fault.frame >= setup.config.camera.frames) {
        throw InputError("--inject-fault " + text + ": expected a rank below " + std::to_string(ranks) +
                         " and a frame below camera.frames (" + std::to_string(setup.config.camera.frames) +
                         "), got rank " + std::to_string(fault.rank) + ", frame " + std::to_string(fault.frame));
      }
      fault.kind = kind == "kill" ? RenderFault::Kind::kill
                                  : (kind == "hash" ? RenderFault::Kind::hash : RenderFault::Kind::error);
      if (fault.kind == RenderFault::Kind::hash && ranks < 2) {
        throw InputError(
            "--inject-fault: expected two ranks or more for a hash fault (one rank compares no "
            "schedules), got " +
            std::to_string(ranks));
      }
      setup.fault = fault;
    }
    if (vm.count("out") != 0) {
      out_dir = vm["out"].as<std::string>();
      if (rank == compositing_rank(setup.config)) {
        // No output may be a file the run reads: the experiment, the volume file and a detached header's data file.
        std::vector<std::string> inputs{file};
        if (!setup.options.volume_file.empty()) {
          for (const std::string& f : gpu::volume_files(setup.options.volume_file)) inputs.push_back(f);
        }
        check_out_dir(out_dir, force, inputs);
        for (const std::int32_t f : setup.options.png_frames) {
          const std::filesystem::path png = std::filesystem::path(out_dir) / png_name(f);
          if (std::filesystem::exists(png)) check_out_file("--out", png.string(), force, inputs);
        }
      }
    }
  } catch (const std::exception& e) {
    checked = failure(e, "");
  }
  if (const int code = agree(checked, rank, ranks); code != 0) return code;

  const bool composites = rank == compositing_rank(setup.config);
  std::ofstream csv;  // made with the first finished frame, so that a run refused before it leaves nothing
  const auto& png_frames = setup.options.png_frames;
  setup.on_frame = [&](const RenderFrameResult& r, const gpu::Image& image) {
    if (!out_dir.empty()) {
      if (!csv.is_open()) {
        std::filesystem::create_directories(out_dir);
        csv.open(std::filesystem::path(out_dir) / "frames.csv", std::ios::binary | std::ios::trunc);
        csv << csv_header(ranks);
      }
      csv << csv_row(r, nullptr) << std::flush;
      if (std::find(png_frames.begin(), png_frames.end(), r.frame) != png_frames.end()) {
        const std::string png = (std::filesystem::path(out_dir) / png_name(r.frame)).string();
        write_out_file("--out", png, true, [&](const std::string& path) { gpu::write_png(path, image); });
      }
    }
    if (vm.count("json") == 0) {
      std::fprintf(stderr, "frame %d: %.2f ms (render max %.2f ms, %d jobs)\n", static_cast<int>(r.frame), r.frame_ms,
                   r.max_render_ms, static_cast<int>(r.jobs));
    }
  };

  // Phase 2: the render. A failing rank names itself and ends the job; the frames written so far stay.
  RenderResult result;
  try {
    result = render_distributed(setup, rank, ranks);
  } catch (const std::exception& e) {
    const Agreement f =
        failure(e, "brickyard render: rank " + std::to_string(rank) + " (device " + std::to_string(rank) + "): ");
    print_error_line(f.message);
    if (!mpi) return f.code;
    mpi->abort(f.code);
  }
  if (result.refused) {
    if (composites) print_error_line(experiment->source + ": " + result.refused->message);
    return 2;
  }
  if (!composites) return 0;

  // The prediction and the results, on the compositing rank.
  const RunResult predicted = predict(setup.config, result.measured, result.effects);
  const Comparison cmp = compare(result.frames, predicted);
  PointResult measured_point;
  measured_point.finished = true;
  RunResult& mr = measured_point.result;
  mr.listing2 = result.listing2;
  mr.effects = predicted.effects;
  mr.reproducible = false;
  RunMetrics& m = mr.metrics;
  m.frames = static_cast<std::int64_t>(result.frames.size());
  for (const RenderFrameResult& r : result.frames) {
    const double n = static_cast<double>(result.frames.size());
    m.mean_max_render_ms += r.max_render_ms / n;
    m.mean_min_render_ms += r.min_render_ms / n;
    m.mean_frame_ms += r.frame_ms / n;
    m.jobs_per_frame += r.jobs / n;
  }
  m.redundancy = redundancy_factor(result.distribution,
                                   BrickGrid(setup.config.scene.volume, setup.config.scene.brick_size).brick_count());
  m.sim_wall_s = result.wall_s;
  std::vector<PointResult> results{measured_point};
  std::vector<std::string> command_line{"brickyard"};
  for (int i = 0; i < argc; ++i) command_line.emplace_back(argv[i]);
  RunRecord record{*experiment, points, results, command_line, setup.options.threads, ranks, false};
  Json summary = summary_json(record);
  Json& point = summary["points"][0];
  Json& metrics = point["metrics"];
  metrics.erase("events");
  metrics["wall_s"] = metrics["sim_wall_s"];
  metrics.erase("sim_wall_s");
  metrics["predicted_mean_frame_ms"] = predicted.metrics.mean_frame_ms;
  metrics["predicted_mean_max_render_ms"] = predicted.metrics.mean_max_render_ms;
  metrics["predicted_mean_min_render_ms"] = predicted.metrics.mean_min_render_ms;
  metrics["mean_frame_error"] = (predicted.metrics.mean_frame_ms - m.mean_frame_ms) / m.mean_frame_ms;
  metrics["mean_abs_frame_error"] = cmp.mean_abs_error;
  metrics["max_abs_frame_error"] = cmp.max_abs_error;
  point["costs"] = Json{{"source", "measured"}};
  double max_span = 0, receive_wait = 0, times_wait = 0, schedule = 0;
  for (const RenderFrameResult& r : result.frames) {
    const double n = static_cast<double>(result.frames.size());
    max_span += *std::max_element(r.device_span_ms.begin(), r.device_span_ms.end()) / n;
    receive_wait += r.receive_wait_ms / n;
    times_wait += r.times_wait_ms / n;
    schedule += r.schedule_ms / n;
  }
  const NetworkParams& net = result.effects.network;
  point["render"] = {{"ranks", ranks},
                     {"backend", result.backend},
                     {"threads", setup.options.threads},
                     {"compositor", result.effects.compositor},
                     {"schedule_hashes_equal", true},
                     {"replay_schedules_match", cmp.schedules_match},
                     {"measured_network", result.effects.network_effects ? Json{{"latency_us", net.latency_us},
                                                                                {"bandwidth_gbps", net.bandwidth_gbps}}
                                                                         : Json(nullptr)},
                     {"ns_per_pixel_layer", result.effects.ns_per_pixel_layer},
                     {"mean_schedule_ms", schedule},
                     {"mean_max_span_ms", max_span},
                     {"mean_receive_wait_ms", receive_wait},
                     {"mean_times_wait_ms", times_wait},
                     {"png_frames", out_dir.empty() ? std::vector<std::int32_t>{} : png_frames}};
  if (!out_dir.empty()) {
    std::string text = csv_header(ranks);
    for (std::size_t f = 0; f < result.frames.size(); ++f) text += csv_row(result.frames[f], &predicted.frames[f]);
    csv.close();
    const auto write_text = [&](const std::string& name, const std::string& body) {
      write_out_file("--out", (std::filesystem::path(out_dir) / name).string(), true, [&](const std::string& path) {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out << body;
        out.flush();
        if (!out) throw std::runtime_error("write failed");
      });
    };
    write_text("frames.csv", text);
    write_text("summary.json", summary.dump(1) + "\n");
    Json config = config_record_json(record, utc_now());
    config["render"] = render_options_json(setup.options);
    write_text("config.json", config.dump(1) + "\n");
  }
  if (vm.count("json") != 0) {
    print_json(summary);
  } else {
    std::fprintf(stderr,
                 "%s on %d ranks (%s), %lld frames: frame %.2f ms measured, %.2f ms predicted (%+.1f%%; per frame "
                 "mean |error| %.1f%%, max %.1f%%); max render %.2f ms measured, %.2f ms predicted; schedules %s\n",
                 experiment->name.c_str(), ranks, result.backend.c_str(), static_cast<long long>(m.frames),
                 m.mean_frame_ms, predicted.metrics.mean_frame_ms,
                 100 * (predicted.metrics.mean_frame_ms - m.mean_frame_ms) / m.mean_frame_ms, 100 * cmp.mean_abs_error,
                 100 * cmp.max_abs_error, m.mean_max_render_ms, predicted.metrics.mean_max_render_ms,
                 cmp.schedules_match ? "replayed alike" : "REPLAYED DIFFERENTLY");
  }
  return 0;
}

}  // namespace brickyard
