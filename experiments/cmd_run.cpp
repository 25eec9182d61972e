// brickyard run: every point of an experiment's sweep through the simulator, and the result files.
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/sim_time.hpp"
#include "core/stats.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/config.hpp"
#include "experiments/mpi_points.hpp"
#include "experiments/network_compare.hpp"
#include "experiments/plot_call.hpp"
#include "experiments/progress.hpp"
#include "experiments/results.hpp"
#include "experiments/resume_log.hpp"
#include "experiments/runner.hpp"
#include "experiments/sweep_table.hpp"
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

// The parts of the frame time (FrameTimeParts) that some finished point has, as table columns; none when every
// frame is its render time alone.
struct PartColumn {
  const char* header;
  double FrameTimeParts::*part;
};
std::vector<PartColumn> part_columns(const RunRecord& record) {
  const PartColumn all[] = {
      {"sched ms", &FrameTimeParts::schedule_ms},          {"render ms", &FrameTimeParts::render_ms},
      {"upload wait ms", &FrameTimeParts::upload_wait_ms}, {"transfer ms", &FrameTimeParts::transfer_ms},
      {"composite ms", &FrameTimeParts::composite_ms},     {"broadcast ms", &FrameTimeParts::broadcast_ms}};
  std::vector<PartColumn> shown;
  bool beyond_render = false;
  for (const PartColumn& c : all) {
    bool any = c.part == &FrameTimeParts::render_ms;
    for (std::size_t i = 0; i < record.points.size() && !any; ++i) {
      any = record.results[i].finished && record.results[i].result.metrics.frame_parts.*c.part > 0;
    }
    if (!any) continue;
    shown.push_back(c);
    beyond_render = beyond_render || c.part != &FrameTimeParts::render_ms;
  }
  if (!beyond_render) shown.clear();
  return shown;
}

void print_summary_table(const RunRecord& record, std::ostream& out) {
  std::vector<std::string> headers{"#"};
  for (const auto& axis : record.experiment.sweep) headers.push_back(axis.key);
  for (const char* h : {"max render ms", "min render ms", "frame ms", "seeds"}) headers.emplace_back(h);
  const std::vector<PartColumn> parts = part_columns(record);
  for (const PartColumn& c : parts) headers.emplace_back(c.header);
  if (!parts.empty()) headers.emplace_back("MB/frame");
  for (const char* h : {"redundancy", "jobs/frame", "frames", "events", "wall s"}) headers.emplace_back(h);
  TextTable table(headers);
  for (std::size_t i = 0; i < record.points.size(); ++i) {
    if (!record.results[i].finished) continue;
    const RunMetrics& m = record.results[i].result.metrics;
    std::vector<std::string> row{std::to_string(i)};
    for (const auto& axis : record.experiment.sweep) row.push_back(value_text(record.points[i].params[axis.key]));
    // The mean over the camera seeds, with its 95% interval when there are several.
    const std::vector<const RunResult*> per_seed = seed_runs(record.results[i]);
    const auto with_ci = [&](double mean, double RunMetrics::*metric) {
      if (per_seed.size() < 2) return fixed(mean, 2);
      std::vector<double> v;
      for (const RunResult* r : per_seed) v.push_back(r->metrics.*metric);
      return fixed(mean, 2) + " +- " + fixed(mean_interval(v).half_width, 2);
    };
    row.push_back(with_ci(m.mean_max_render_ms, &RunMetrics::mean_max_render_ms));
    row.push_back(with_ci(m.mean_min_render_ms, &RunMetrics::mean_min_render_ms));
    row.push_back(with_ci(m.mean_frame_ms, &RunMetrics::mean_frame_ms));
    row.push_back(std::to_string(per_seed.size()));
    for (const PartColumn& c : parts) row.push_back(fixed(m.frame_parts.*c.part, 2));
    if (!parts.empty()) row.push_back(fixed(m.bytes_moved_per_frame / 1e6, 3));
    row.push_back(fixed(m.redundancy, 3));
    row.push_back(fixed(m.jobs_per_frame, 1));
    row.push_back(std::to_string(m.frames));
    row.push_back(std::to_string(m.events));
    row.push_back(fixed(m.sim_wall_s, 3));
    table.add_row(std::move(row));
  }
  table.print(out);
  if (!parts.empty()) {
    out << "frame ms = the parts from sched to broadcast (experiments/README.md, \"Where the frame time goes\"); "
           "MB/frame: "
           "network bytes per frame (10^6)\n";
  }
}

// The experiment of `brickyard run` without a file: the configuration of an empty file, the paper's scene.
Experiment default_experiment() {
  Experiment e = parse_experiment(Json::object(), "(defaults)", "");
  e.name = "defaults";
  return e;
}

int default_threads() { return static_cast<int>(std::max(1U, std::thread::hardware_concurrency())); }

}  // namespace

int cmd_run(int argc, char** argv) {
  po::options_description options("options", 120, 60);
  // One option per line reads better than what the formatter makes of the chain.
  // clang-format off
  options.add_options()
      ("file", po::value<std::string>(),
       "the experiment file (JSON; keys in experiments/README.md); without one, the defaults (the paper's scene)")
      ("set", po::value<std::vector<std::string>>()->composing(),
       "KEY=VALUE[,VALUE...]: override a key, or sweep it when given several values (repeatable); a range "
       "A:B or A:B:STEP of integers sweeps A, A+STEP, ... up to B (cluster.devices=2:16)")
      ("frames", po::value<std::int64_t>(), "shorthand for --set camera.frames=N")
      ("seeds", po::value<std::int64_t>(),
       "shorthand for --set camera.seeds=N: repeat every point on N camera paths (seeds camera.seed, +1, ...) and "
       "report the mean and its 95% interval")
      ("out", po::value<std::string>(), "write summary.json, frames.csv and config.json into this directory")
      ("force", "let --out overwrite an earlier result")
      ("resume", po::value<std::string>(),
       "DIR: finish the run whose --out was DIR (killed, interrupted or out of disk): only the points its log lacks "
       "run, and the results are those of an uninterrupted run")
      ("threads", po::value<std::int64_t>()->default_value(default_threads()),
       "points run on up to this many threads (default: this machine's cores)")
      ("pivot", po::value<std::string>(),
       "ROWS,COLUMNS: also print --metric as a grid over two swept keys, the best of each row marked")
      ("metric", po::value<std::string>()->default_value("mean_max_render_ms"),
       "with --pivot: the metric of the grid (a key of the summary's metrics)")
      ("json", "print the summary as one JSON document on stdout")
      ("trace-frame", po::value<std::int64_t>(),
       "N: also write every event of frame N (jobs, transfers, compositing) to DIR/events-frameN.csv (needs --out)")
      ("plot", "after writing the results, draw every figure that applies into DIR/plots with plot/all.py "
               "(needs --out, /usr/bin/python3 and python3-matplotlib)");
  // clang-format on
  po::positional_options_description positional;
  positional.add("file", 1);
  const CommandSpec spec{"run",
                         "[FILE] [--set KEY=VALUE[,VALUE...]|KEY=A:B[:STEP]]... [--frames N] [--seeds N] "
                         "[--out DIR [--force] | --resume DIR] [--threads N] [--pivot ROWS,COLUMNS [--metric NAME]] "
                         "[--json] [--trace-frame N] [--plot]",
                         "Runs every point of the experiment's sweep (keys cross) through the simulator and prints a "
                         "table on stderr, or the summary on stdout with --json."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, &positional, argc, argv, vm)) return 0;

  const bool has_file = vm.count("file") != 0;
  Experiment experiment = has_file ? load_experiment(vm["file"].as<std::string>()) : default_experiment();
  if (vm.count("set") != 0) {
    for (const auto& text : vm["set"].as<std::vector<std::string>>()) apply_set(experiment, parse_set_option(text));
  }
  if (vm.count("frames") != 0) {
    const std::int64_t frames = option_int(vm, "frames", 1, 100'000'000);
    apply_set(experiment, SetOption{"camera.frames", {Json(frames)}, "--frames"});
  }
  if (vm.count("seeds") != 0) {
    apply_set(experiment, SetOption{"camera.seeds", {Json(option_int(vm, "seeds", 1, 1000))}, "--seeds"});
  }
  const int threads = static_cast<int>(option_int(vm, "threads", 1, 1024));
  const bool json = vm.count("json") != 0;
  const bool resume = vm.count("resume") != 0;
  const std::string out_option = vm.count("out") != 0 ? vm["out"].as<std::string>() : "";
  const std::string out_dir =
      resume ? resume_dir(vm["resume"].as<std::string>(), out_option, vm.count("force") != 0) : out_option;
  std::optional<PivotRequest> pivot;
  if (vm.count("pivot") != 0) {
    pivot = parse_pivot(vm["pivot"].as<std::string>(), vm["metric"].as<std::string>(), experiment);
  } else if (!vm["metric"].defaulted()) {
    throw InputError("--metric: expected --pivot ROWS,COLUMNS beside it, got no --pivot");
  }
  const std::vector<Point> points = expand_points(experiment);
  // The experiment file and the traces it replays are inputs: no result file may replace them, even with --force.
  std::vector<std::string> inputs;
  if (has_file) inputs.push_back(vm["file"].as<std::string>());
  for (const Point& p : points) {
    if (!p.config.costs.trace_path.empty()) inputs.push_back(p.config.costs.trace_path);
    if (!p.config.costs.reference_path.empty()) inputs.push_back(p.config.costs.reference_path);
  }
  if (vm.count("out") != 0 || resume) check_out_dir(out_dir, vm.count("force") != 0 || resume, inputs);  // "" too
  const bool plot = vm.count("plot") != 0;
  std::int32_t trace_frame = -1;
  if (vm.count("trace-frame") != 0) {
    trace_frame = static_cast<std::int32_t>(option_int(vm, "trace-frame", 0, 100'000'000 - 1));
    for (const Point& p : points) {
      if (trace_frame >= p.config.camera.frames) {
        throw InputError("--trace-frame: expected a frame below camera.frames = " +
                         std::to_string(p.config.camera.frames) + ", got " + std::to_string(trace_frame));
      }
    }
  }
  if ((plot || trace_frame >= 0) && out_dir.empty()) {
    throw InputError(std::string(plot ? "--plot" : "--trace-frame") + ": expected --out DIR to write into, got none");
  }
  const std::string plot_script = plot ? find_plot_script() : std::string();
  // Every point's resolved configuration is what a resume must find in the log; the points it holds are not run.
  const Json identity = run_identity(experiment, points);
  std::vector<PointResult> logged = resume ? read_resume_logs("--resume " + out_dir, out_dir, identity, points.size())
                                           : std::vector<PointResult>(points.size());
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!logged[i].finished) todo.push_back(i);
  }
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
  run.trace_frame = trace_frame;
  run.stop_requested = [&] { return sigint.interrupted(); };
  run.on_progress = [&](std::int64_t done, std::int64_t total) { bar.update(done, total); };
  std::size_t finished = 0;
  const std::size_t mine = mpi ? points_of_rank(todo.size(), mpi->rank(), mpi->size()).size() : todo.size();
  std::optional<ResumeLogWriter> log;
  if (!out_dir.empty()) log.emplace("--out " + out_dir, resume_log_path(out_dir, mpi ? mpi->rank() : 0), identity);
  if (resume && root) {
    std::cerr << "resuming " << out_dir << ": " << points.size() - todo.size() << " of " << points.size()
              << " points from its log, " << todo.size() << " to run" << std::endl;
  }
  const std::string rank_note = mpi ? " on rank " + std::to_string(mpi->rank()) : "";
  bar.set_points(static_cast<std::int64_t>(mine));
  run.on_point_done = [&](std::size_t i, const PointResult& point) {
    if (log) log->append(i, point);
    const RunResult& r = point.result;
    ++finished;
    bar.point_done();
    if (tty) return;
    std::cerr << "point " << i << " done (" << finished << "/" << mine << rank_note
              << "): " << params_line(points[i].params) << ": max render " << fixed(r.metrics.mean_max_render_ms, 2)
              << " ms, frame " << fixed(r.metrics.mean_frame_ms, 2) << " ms, " << fixed(r.metrics.sim_wall_s, 3)
              << " s (" << point_setup_text(points[i]) << ")" << std::endl;
  };
  const auto run_all = [&] {
    try {
      if (log) {
        // --force: the earlier run's logs go first, on every rank before any rank starts its own.
        if (!resume && root) remove_resume_logs(out_dir);
        if (mpi) mpi->barrier();
        log->open();
      }
      return mpi ? run_points_mpi(points, run, *mpi, &todo) : run_points(points, run, &todo);
    } catch (const SimTimeOverflow& e) {
      if (log) log->abandon();
      throw InputError(experiment.source + ": " + e.what() +
                       "; check the cost coefficients (costs.alpha, beta, gamma), the network (cluster.network) and "
                       "the effects' parameters");
    } catch (...) {
      if (log) log->abandon();  // a run that kept no point leaves nothing behind
      throw;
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
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (logged[i].finished) results[i] = std::move(logged[i]);
  }

  for (std::size_t i = 0; i < results.size(); ++i) {
    if (!results[i].finished || results[i].result.listing2.converged) continue;
    std::cerr << "note: point " << i << " (" << params_line(points[i].params)
              << "): Listing 2: " << describe(results[i].result.listing2) << std::endl;
  }
  RunRecord record{experiment, points, results, command_line, threads, ranks, sigint.interrupted()};
  const Json summary = summary_json(record);
  if (trace_frame >= 0) write_trace_events(out_dir, record, trace_frame, vm.count("force") != 0);
  if (!out_dir.empty()) write_results(out_dir, record, summary, vm.count("force") != 0 || resume);
  if (json) {
    print_json(summary);
  } else {
    std::cerr << "experiment " << experiment.name << ": " << points.size() << " points; " << run_setup_line(points)
              << '\n';
    print_summary_table(record, std::cerr);
    if (summary.contains("comparison")) {
      std::cerr << '\n';
      if (summary["comparison"]["table"] == "network") {
        print_network_comparison(summary["comparison"], std::cerr);
      } else {
        print_table1(summary["comparison"], std::cerr);
      }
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
  if (pivot) {
    std::cerr << '\n';
    print_pivot(summary, *pivot, std::cerr);
  }
  if (plot) {
    const int status = run_plot_script(plot_script, out_dir, out_dir + "/plots");
    if (status != 0) return status;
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
