#pragma once
// What `brickyard run` writes: the summary (also what --json prints), the per-frame CSV and the resolved
// configuration with version, seeds, command line and date.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "experiments/config.hpp"
#include "experiments/json_input.hpp"
#include "experiments/runner.hpp"

namespace brickyard {

struct RunRecord {
  const Experiment& experiment;
  const std::vector<Point>& points;
  const std::vector<PointResult>& results;
  std::vector<std::string> command_line;  // "brickyard", "run", FILE, …
  int threads{1};
  int ranks{1};
  bool interrupted{false};
};

// {"experiment":name, "points":[{"index":i, "params":{…}, "metrics":{…}, "effects":[…], "seed":s,
// "camera_seed":c, "r_ms":r, "costs":{"source":"model", "model":preset, "alpha":a, "beta":b, "gamma":g} or
// {"source":"trace", "trace":path}}, …]} over the finished points, plus "comparison" for a Table 1 experiment and
// "interrupted":true when SIGINT stopped the run.
Json summary_json(const RunRecord& record);

// The keys of every summary point's "metrics", in their order there (what --metric and plot/sweep.py accept).
std::vector<std::string> metric_names();

// config.json: version, command line, date, and every point's resolved configuration and seeds.
Json config_record_json(const RunRecord& record, const std::string& date);

// frames.csv: one row per finished point and frame.
void write_frames_csv(std::ostream& out, const RunRecord& record);

// InputError unless `dir` can take a new result: a directory whose summary.json, frames.csv and config.json pass
// check_out_file (none exists without force, none is one of `inputs` even with it, links are followed), or a
// directory that does not exist yet, where the nearest existing one can take new files. Makes nothing, so that a run
// that fails leaves nothing behind, and a run never computes results it then cannot keep.
void check_out_dir(const std::string& dir, bool force, const std::vector<std::string>& inputs);

// Writes DIR/summary.json, DIR/frames.csv and DIR/config.json, each through write_out_file (replacing an earlier
// file only with force), making DIR first.
void write_results(const std::string& dir, const RunRecord& record, const Json& summary, bool force);
// DIR/events-frameN.csv: every finished point's events of frame N (--trace-frame), one row each:
// point,kind,device,peer,start_ms,end_ms,bytes with kind job (peer: its index in the frame plan), image, broadcast or
// upload (device: the receiver, peer: the sender, -1 from outside; start: queued, end: arrived) or composite.
void write_trace_events(const std::string& dir, const RunRecord& record, std::int32_t frame, bool force);

// The current UTC time as ISO 8601 ("2025-01-31T12:00:00Z").
std::string utc_now();

}  // namespace brickyard
