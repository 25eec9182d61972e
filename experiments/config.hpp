#pragma once
// The experiment schema: a JSON experiment file (plus --set options) → the points of its sweep, each a complete
// SimConfig (sim/scene.hpp). Every key and its example are in experiments/README.md.
//
// Defaults are the initialisers of the C++ structs: a point starts from SimConfig{} and every key written in the
// file, the sweep or a --set overwrites one field. The one exception, costs.model, also sets its preset's
// coefficients and policy.r_ms where no key writes them (sim/cost_presets.hpp). Unknown keys are refused everywhere; a
// wrong type or range is the one line "SOURCE: /json/pointer: expected …, got …" (SOURCE is the file, or "--set KEY").
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "experiments/json_input.hpp"
#include "sim/scene.hpp"

namespace brickyard {

// Where each key of a configuration was last written ("cluster.devices" → the file's /sweep/cluster.devices/2), so
// an inconsistency found once a point is complete names the value that caused it.
using Origins = std::map<std::string, JsonWhere, std::less<>>;

struct SweepAxis {
  std::string key;               // a dotted key: a field ("cluster.devices") or a section ("cluster.network")
  std::vector<Json> values;      // as written
  std::vector<JsonWhere> where;  // where each value came from
};

struct Override {
  std::string key;
  Json value;
  JsonWhere where;
};

struct Experiment {
  std::string source;    // the file as named on the command line (error lines start with it)
  std::string base_dir;  // relative paths inside the file (costs.trace) are relative to this
  std::string name;      // "name", or the file's stem
  std::string description;
  // "", "table1" (the paper's Table 1), "network" (network models against SimGrid) or "fidelity" (every point
  // against the point of the same parameters whose costs.source is trace, experiments/fidelity.hpp)
  std::string compare;
  SimConfig base;  // the file without its sweep
  Origins base_origins;
  std::vector<SweepAxis> sweep;     // crossed in this order, the first axis varying slowest
  std::vector<Override> overrides;  // --set with one value on a key that is not swept, applied last
};

struct Point {
  Json params;  // every swept key → its value at this point, in sweep order
  SimConfig config;
  Origins origins;
  std::vector<std::uint64_t> camera_seeds;  // the camera paths the point runs on (camera_seeds_of(config))
};

// Reads and validates a file; InputError on any problem.
Experiment load_experiment(const std::string& path);
// The same from a parsed document; `source` names it in errors, `base_dir` resolves relative paths.
Experiment parse_experiment(const Json& doc, const std::string& source, const std::string& base_dir);

// "--set KEY=VALUE[,VALUE…]". Values split at commas outside brackets, braces and quotes; each is JSON when it
// parses as JSON, else a string (so policy.variant=cluster and scene.volume=[512,512,256] both work).
struct SetOption {
  std::string key;
  std::vector<Json> values;
  std::string option;  // what errors name: the option that gave the values ("--seeds"); empty: "--set KEY"
};
// The key must be one of the schema's; with `render_section`, a key under "render." is also taken (brickyard render
// reads those itself, experiments/render_options.hpp apply_render_sets).
SetOption parse_set_option(std::string_view text, bool render_section = false);
// One value on a key the file does not sweep overrides it; on a swept key it replaces that axis' values, as do
// several values, which otherwise add a new axis after the file's.
void apply_set(Experiment& experiment, const SetOption& option);

// Every point of the sweep, validated as a whole (memory for one brick, list lengths against the device count,
// the trace file, ...). Throws InputError naming the value and, for a swept experiment, the point. Each call reads
// its trace files and builds its content volumes anew, once: the points that share one share it.
std::vector<Point> expand_points(const Experiment& experiment);

// The camera seeds a point repeats over: camera.seeds' list, or its count of seeds from camera.seed on.
std::vector<std::uint64_t> camera_seeds_of(const SimConfig& config);

// A configuration in the schema's own form, every key present: what config.json records for each point. Parsing it
// back (with an empty base_dir) gives the same configuration.
Json config_to_json(const SimConfig& config);

// Every dotted key the schema knows (fields and sections), in schema order: what sweep and --set accept.
std::vector<std::string> schema_keys();

}  // namespace brickyard
