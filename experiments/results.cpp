#include "experiments/results.hpp"

#include <unistd.h>
#include <charconv>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "core/stats.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/fidelity.hpp"
#include "experiments/network_compare.hpp"
#include "experiments/resume_log.hpp"
#include "experiments/table1.hpp"
#include "experiments/version.hpp"

namespace brickyard {

namespace {

Json metrics_json(const RunMetrics& m) {
  Json j;
  j["mean_max_render_ms"] = m.mean_max_render_ms;
  j["mean_min_render_ms"] = m.mean_min_render_ms;
  j["mean_frame_ms"] = m.mean_frame_ms;
  j["redundancy"] = m.redundancy;
  j["jobs_per_frame"] = m.jobs_per_frame;
  j["mean_scheduler_ms"] = m.mean_scheduler_ms;
  j["bricks_moved_per_frame"] = m.bricks_moved_per_frame;
  // Where mean_frame_ms goes: the means of the parts of sim/frame_engine.hpp's FrameBreakdown, which add up to it.
  j["frame_schedule_ms"] = m.frame_parts.schedule_ms;
  j["frame_render_ms"] = m.frame_parts.render_ms;
  j["frame_upload_wait_ms"] = m.frame_parts.upload_wait_ms;
  j["frame_transfer_ms"] = m.frame_parts.transfer_ms;
  j["frame_composite_ms"] = m.frame_parts.composite_ms;
  j["frame_broadcast_ms"] = m.frame_parts.broadcast_ms;
  j["bytes_moved_per_frame"] = m.bytes_moved_per_frame;
  j["frames"] = m.frames;
  j["events"] = m.events;
  j["sim_wall_s"] = m.sim_wall_s;
  if (m.job_errors > 0) {
    j["job_error_median"] = m.job_error_median;
    j["job_error_p95"] = m.job_error_p95;
    j["job_errors"] = m.job_errors;
  }
  return j;
}

// A point's camera seeds; a Point made without expand_points runs camera.seed alone.
std::vector<std::uint64_t> seeds_of(const Point& p) {
  return p.camera_seeds.empty() ? std::vector<std::uint64_t>{p.config.camera.seed} : p.camera_seeds;
}

// Every metric's 95% confidence half-width over the camera seeds (Student t, seeds − 1 degrees of freedom).
Json metrics_ci95(const std::vector<const RunResult*>& runs) {
  std::vector<Json> each;
  for (const RunResult* r : runs) each.push_back(metrics_json(r->metrics));
  Json ci = Json::object();
  for (const auto& [key, first] : each.front().items()) {
    std::vector<double> values;
    for (const Json& m : each) values.push_back(m[key].get<double>());
    ci[key] = mean_interval(values).half_width;
  }
  return ci;
}

// Shortest text that reads back as the same double.
void put_number(std::string& line, double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  line.append(buffer, ec == std::errc() ? end : buffer);
}

void write_file(const std::filesystem::path& path, const std::string& text, bool replace) {
  write_out_file("--out", path.string(), replace, [&](const std::string& file) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("write failed");
  });
}

// Where the point's job costs came from: the trace, or the model's preset and the coefficients it ran with (explicit
// keys may have changed the preset's).
Json costs_json(const CostParams& costs) {
  Json j;
  if (costs.source == CostSourceKind::trace) {
    j = Json{{"source", "trace"}, {"trace", costs.trace_path}};
  } else {
    const char* source = costs.source == CostSourceKind::closed_form ? "closed_form"
                         : costs.source == CostSourceKind::content   ? "content"
                                                                     : "model";
    j = Json{{"source", source},
             {"model", std::string(to_string(costs.model))},
             {"alpha", costs.coefficients.alpha},
             {"beta", costs.coefficients.beta},
             {"gamma", costs.coefficients.gamma}};
    if (costs.source != CostSourceKind::model) j["delta"] = costs.coefficients.delta;
    if (costs.source != CostSourceKind::closed_form) j["subsample"] = costs.subsample;
    if (costs.source == CostSourceKind::content) {
      j["trace"] = costs.trace_path;
      j["cell"] = costs.cell;
      j["cell_samples"] = costs.cell_samples;
    }
  }
  j["rung"] = rung_label(costs);
  if (!costs.reference_path.empty()) j["reference"] = costs.reference_path;
  return j;
}

// Which device holds which brick at the start (plot/all.py draws it on the brick grid).
Json distribution_json(const SimConfig& config, const Distribution& dist) {
  const BrickGrid grid(config.scene.volume, config.scene.brick_size);
  const auto counts = grid.counts();
  Json bricks_of = Json::array();
  for (const auto& bricks : dist.bricks_of) {
    Json ids = Json::array();
    for (const BrickId b : bricks) ids.push_back(b.value());
    bricks_of.push_back(std::move(ids));
  }
  return Json{{"grid", {counts[0], counts[1], counts[2]}}, {"bricks_of", std::move(bricks_of)}};
}

constexpr const char* kResultFiles[] = {"summary.json", "frames.csv", "config.json"};

}  // namespace

std::vector<std::string> metric_names() {
  std::vector<std::string> names;
  const Json metrics = metrics_json(RunMetrics{});
  for (const auto& [key, value] : metrics.items()) names.push_back(key);
  return names;
}

Json summary_json(const RunRecord& record) {
  Json summary;
  summary["experiment"] = record.experiment.name;
  Json points = Json::array();
  const bool fidelity = record.experiment.compare == "fidelity";
  const FidelityComparison comparison =
      fidelity ? compare_fidelity(record.points, record.results) : FidelityComparison{};
  for (std::size_t i = 0; i < record.points.size(); ++i) {
    if (!record.results[i].finished) continue;
    const Point& p = record.points[i];
    const RunResult& r = record.results[i].result;
    Json point;
    point["index"] = i;
    point["params"] = p.params;
    point["metrics"] = metrics_json(r.metrics);
    const std::vector<std::uint64_t> seeds = seeds_of(p);
    point["camera_seeds"] = seeds;
    const std::vector<const RunResult*> runs = seed_runs(record.results[i]);
    if (runs.size() >= 2) point["metrics_ci95"] = metrics_ci95(runs);
    Json per_seed = Json::array();
    for (std::size_t k = 0; k < seeds.size() && k < runs.size(); ++k) {
      per_seed.push_back({{"camera_seed", seeds[k]}, {"metrics", metrics_json(runs[k]->metrics)}});
    }
    point["per_seed"] = std::move(per_seed);
    if (fidelity && !comparison.point_metrics[i].is_null()) point["metrics"].update(comparison.point_metrics[i]);
    point["effects"] = r.effects;
    point["seed"] = p.config.seed;
    point["camera_seed"] = seeds.front();
    point["r_ms"] = p.config.policy.r_ms;
    point["costs"] = costs_json(p.config.costs);
    point["listing2"] = {{"converged", r.listing2.converged},
                         {"table_too_large", r.listing2.table_too_large},
                         {"rounds", r.listing2.rounds},
                         {"swaps", r.listing2.swaps}};
    if (!r.reproducible) point["reproducible"] = false;  // a measured wall time entered the results
    point["distribution"] = distribution_json(p.config, r.distribution);
    points.push_back(std::move(point));
  }
  summary["points"] = std::move(points);
  if (record.experiment.compare == "table1") summary["comparison"] = compare_table1(record.points, record.results);
  if (record.experiment.compare == "network") summary["comparison"] = compare_network(record.points, record.results);
  if (fidelity) summary["fidelity"] = comparison.summary;
  if (record.interrupted) summary["interrupted"] = true;
  return summary;
}

Json config_record_json(const RunRecord& record, const std::string& date) {
  Json doc;
  doc["experiment"] = record.experiment.name;
  doc["description"] = record.experiment.description;
  doc["file"] = record.experiment.source;
  doc["brickyard_version"] = std::string(version());
  std::string line;
  for (const auto& arg : record.command_line) {
    const bool plain = !arg.empty() && arg.find_first_of(" \t\n'\"\\$`*?[]{}()<>|&;#~") == std::string::npos;
    std::string quoted = "'";
    for (const char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += (line.empty() ? "" : " ") + (plain ? arg : quoted + "'");
  }
  doc["command_line"] = line;
  doc["date"] = date;
  doc["threads"] = record.threads;
  doc["ranks"] = record.ranks;
  doc["interrupted"] = record.interrupted;
  Json points = Json::array();
  const bool fidelity = record.experiment.compare == "fidelity";
  const FidelityComparison comparison =
      fidelity ? compare_fidelity(record.points, record.results) : FidelityComparison{};
  for (std::size_t i = 0; i < record.points.size(); ++i) {
    const Point& p = record.points[i];
    Json point;
    point["index"] = i;
    point["finished"] = record.results[i].finished;
    point["params"] = p.params;
    point["seed"] = p.config.seed;
    point["camera_seeds"] = seeds_of(p);
    point["config"] = config_to_json(p.config);
    points.push_back(std::move(point));
  }
  doc["points"] = std::move(points);
  return doc;
}

void write_frames_csv(std::ostream& out, const RunRecord& record) {
  std::size_t devices = 0;
  for (std::size_t i = 0; i < record.points.size(); ++i) {
    if (record.results[i].finished)
      devices = std::max(devices, static_cast<std::size_t>(record.points[i].config.cluster.devices));
  }
  std::string line =
      "point,camera_seed,frame,max_render_ms,min_render_ms,frame_ms,jobs,splits,merges,bytes_moved,events,scheduler_"
      "ms,bricks_moved";
  for (std::size_t d = 0; d < devices; ++d) {
    line += ",render_ms_d";
    line += std::to_string(d);
  }
  out << line << '\n';
  for (std::size_t i = 0; i < record.points.size(); ++i) {
    if (!record.results[i].finished) continue;
    const std::vector<std::uint64_t> seeds = seeds_of(record.points[i]);
    const std::vector<const RunResult*> runs = seed_runs(record.results[i]);
    for (std::size_t k = 0; k < runs.size() && k < seeds.size(); ++k) {
      for (const FrameRecord& f : runs[k]->frames) {
        line = std::to_string(i);
        (line += ',') += std::to_string(seeds[k]);
        (line += ',') += std::to_string(f.frame);
        for (const double v : {f.max_render_ms, f.min_render_ms, f.frame_ms}) put_number(line += ',', v);
        for (const std::int64_t v :
             {std::int64_t{f.jobs}, std::int64_t{f.splits}, std::int64_t{f.merges}, f.bytes_moved, f.events}) {
          (line += ',') += std::to_string(v);
        }
        put_number(line += ',', f.scheduler_ms);
        (line += ',') += std::to_string(f.bricks_moved);
        for (std::size_t d = 0; d < devices; ++d) {
          line += ',';
          if (d < f.device_render_ms.size()) put_number(line, f.device_render_ms[d]);
        }
        out << line << '\n';
      }
    }
  }
}

void check_out_dir(const std::string& dir, bool force, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  check_out_name("--out", dir);
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw InputError("--out " + dir + ": expected a directory, got a file");
    for (const char* name : kResultFiles) {
      if (!force && fs::exists(fs::path(dir) / name, ec)) {
        throw InputError("--out " + dir + ": expected a directory without an earlier result, got one with " + name +
                         " (pass --force to overwrite it)");
      }
      // Each result file as write_out_file will find it: links followed, not an input, not a special file.
      check_out_file("--out", (fs::path(dir) / name).string(), true, inputs);
    }
    const std::vector<std::string> logs = resume_log_paths(dir);
    if (!force && !logs.empty()) {
      throw InputError("--out " + dir + ": expected a directory without an earlier result, got one with " +
                       fs::path(logs.front()).filename().string() + ", an earlier run's log (pass --resume " + dir +
                       " to finish that run, or --force to start over)");
    }
    for (const std::string& log : logs) check_out_file("--out", log, true, inputs);
    return;
  }
  // Nothing is made before the run (a failed run leaves nothing behind): the nearest existing folder must take a
  // new one, and the names below it must be names a folder can have.
  fs::path p = fs::absolute(dir, ec).lexically_normal();
  std::vector<std::string> below;
  while (!p.empty() && !fs::exists(p, ec)) {
    if (p.has_filename()) below.push_back(p.filename().string());
    if (p == p.parent_path()) break;
    p = p.parent_path();
  }
  if (!fs::is_directory(p, ec)) {
    throw InputError("--out " + dir + ": expected a directory to make in an existing one, got " + p.string() +
                     ", which is no directory");
  }
  for (const std::string& name : below) {
    if (name.size() > 255) {
      throw InputError("--out " + dir + ": expected folder names of at most 255 bytes, got one of " +
                       std::to_string(name.size()));
    }
  }
  check_dir_takes_files("--out " + dir, p.string());
}

void write_results(const std::string& dir, const RunRecord& record, const Json& summary, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out " + dir + ": cannot create the directory (" + ec.message() + ")");
  std::ostringstream csv;
  write_frames_csv(csv, record);
  write_file(fs::path(dir) / "frames.csv", csv.str(), force);
  write_file(fs::path(dir) / "config.json", config_record_json(record, utc_now()).dump(2) + "\n", force);
  // The summary last: its presence says the other two are complete.
  write_file(fs::path(dir) / "summary.json", summary.dump(2) + "\n", force);
}

void write_trace_events(const std::string& dir, const RunRecord& record, std::int32_t frame, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out " + dir + ": cannot create the directory (" + ec.message() + ")");
  constexpr const char* kinds[] = {"job", "image", "broadcast", "upload", "composite"};
  std::string text = "point,kind,device,peer,start_ms,end_ms,bytes\n";
  for (std::size_t i = 0; i < record.points.size(); ++i) {
    if (!record.results[i].finished) continue;
    for (const EngineTraceEvent& e : record.results[i].result.trace) {
      std::string line = std::to_string(i);
      (line += ',') += kinds[static_cast<int>(e.kind)];
      (line += ',') += std::to_string(e.device);
      (line += ',') += std::to_string(e.peer);
      put_number(line += ',', e.start.ms());
      put_number(line += ',', e.end.ms());
      (line += ',') += std::to_string(e.bytes);
      text += line + '\n';
    }
  }
  write_file(fs::path(dir) / ("events-frame" + std::to_string(frame) + ".csv"), text, force);
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

}  // namespace brickyard
