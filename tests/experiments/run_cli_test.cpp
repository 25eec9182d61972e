// The contract of `brickyard run`, on the built binary with a tiny scene: the summary's shape, sweeps and --set,
// threads, result files, --out protection, SIGINT, and one error line per kind of bad input.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace brickyard {
namespace {

// Ordered, so that a sweep written here crosses in the order written.
using json = nlohmann::ordered_json;
using testing::CommandResult;
using testing::expect_input_error;
using testing::lines_of;
using testing::parse_stdout;
using testing::read_file;
using testing::run_brickyard;
using testing::TempDir;

// 64³ voxels in 32³ bricks (8 bricks), a 32² image, a few frames: milliseconds per point.
json tiny_experiment() {
  return json::parse(R"({
    "name": "tiny",
    "scene": {"volume": 64, "brick_size": 32, "image": [32, 32]},
    "cluster": {"memory_mib": 1, "reserve_mib": 0},
    "camera": {"frames": 4},
    "sweep": {"cluster.devices": [2, 3]}
  })");
}

json run_json(const TempDir& dir, const json& experiment, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"run", dir.write("exp.json", experiment.dump()), "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  return parse_stdout<json>(run_brickyard(args));
}

// The summary without the wall-clock times, which are the only values allowed to differ between runs.
json without_wall_times(json summary) {
  for (auto& p : summary["points"]) {
    p["metrics"].erase("sim_wall_s");
    for (auto& s : p["per_seed"]) s["metrics"].erase("sim_wall_s");
  }
  return summary;
}

TEST(Run, TheSummaryHasOnePointPerSweepValueWithEveryDocumentedMetric) {
  TempDir dir;
  const json s = run_json(dir, tiny_experiment());
  EXPECT_EQ(s["experiment"], "tiny");
  ASSERT_EQ(s["points"].size(), 2u);
  const std::set<std::string> metrics{"mean_max_render_ms",
                                      "mean_min_render_ms",
                                      "mean_frame_ms",
                                      "redundancy",
                                      "jobs_per_frame",
                                      "frame_schedule_ms",
                                      "frame_render_ms",
                                      "frame_upload_wait_ms",
                                      "frame_transfer_ms",
                                      "frame_composite_ms",
                                      "frame_broadcast_ms",
                                      "bytes_moved_per_frame",
                                      "mean_scheduler_ms",
                                      "bricks_moved_per_frame",
                                      "frames",
                                      "events",
                                      "sim_wall_s"};
  for (std::size_t i = 0; i < 2; ++i) {
    const json& p = s["points"][i];
    EXPECT_EQ(p["params"], json({{"cluster.devices", i + 2}}));
    std::set<std::string> keys;
    for (const auto& [k, v] : p["metrics"].items()) {
      keys.insert(k);
      EXPECT_TRUE(v.is_number() && std::isfinite(v.get<double>())) << k << " = " << v;
    }
    EXPECT_EQ(keys, metrics);
    EXPECT_EQ(p["metrics"]["frames"], 4);
    EXPECT_GE(p["metrics"]["mean_max_render_ms"].get<double>(), p["metrics"]["mean_min_render_ms"].get<double>());
    EXPECT_GE(p["metrics"]["redundancy"].get<double>(), 1.0);
  }
}

// Every point says how Listing 2 ended. 64 bricks on 8 devices of 13 bricks converge after swaps, silently (the tiny
// scene's devices hold every brick: no swap exists, 0 rounds). 512³ voxels in 8³ bricks (262144) on two devices of
// 300 MiB (180k bricks each) would need a table of 9.4e10 additions, past the bound of 2^36: it is not built
// (before, the set-up alone took 77 s), the distribution stays Listing 1's, and stderr says so.
TEST(Run, EveryPointSaysHowListingTwoEndedAndATableTooLargeIsNotBuilt) {
  TempDir dir;
  const json spread = json::parse(R"({"scene": {"volume": 128, "brick_size": 32, "image": [16, 16]},
                                     "cluster": {"devices": 8, "memory_mib": 1, "reserve_mib": 0},
                                     "camera": {"frames": 1}})");
  const CommandResult small = run_brickyard({"run", dir.write("spread.json", spread.dump()), "--json"});
  ASSERT_EQ(small.exit_code, 0) << small.err;
  const json l = json::parse(small.out)["points"][0]["listing2"];
  EXPECT_EQ(l["converged"], true) << l;
  EXPECT_EQ(l["table_too_large"], false) << l;
  EXPECT_GE(l["rounds"].get<int>(), 2) << l;  // the last pass makes no swap
  EXPECT_GT(l["swaps"].get<int>(), 0) << l;
  EXPECT_EQ(small.err.find("Listing 2"), std::string::npos) << small.err;
  const json full = run_json(dir, tiny_experiment())["points"][0]["listing2"];
  EXPECT_EQ(full, json::parse(R"({"converged": true, "table_too_large": false, "rounds": 0, "swaps": 0})"));
  const json big = json::parse(R"({"scene": {"volume": 512, "voxel_bytes": 1, "brick_size": 8, "image": [16, 16]},
                                  "cluster": {"devices": 2, "memory_mib": 300}, "camera": {"frames": 1}})");
  const CommandResult r = run_brickyard({"run", dir.write("big.json", big.dump()), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json p = json::parse(r.out)["points"][0];
  EXPECT_EQ(p["listing2"], json::parse(R"({"converged": false, "table_too_large": true, "rounds": 0, "swaps": 0})"));
  EXPECT_GT(p["metrics"]["redundancy"].get<double>(), 1.0);
  EXPECT_NE(r.err.find("note: point 0 ((no sweep)): Listing 2: not run: its table of devices x bricks would pass "
                       "268435456 entries or 68719476736 additions"),
            std::string::npos)
      << r.err;
}

TEST(Run, SetWithSeveralValuesAddsAnAxisThatCrossesTheFilesSweep) {
  TempDir dir;
  const json s = run_json(dir, tiny_experiment(), {"--set", "policy.variant=standard,no-redundancy"});
  ASSERT_EQ(s["points"].size(), 4u);
  const std::vector<std::pair<int, std::string>> expected{
      {2, "standard"}, {2, "no-redundancy"}, {3, "standard"}, {3, "no-redundancy"}};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(s["points"][i]["params"],
              json({{"cluster.devices", expected[i].first}, {"policy.variant", expected[i].second}}));
  }
  // No redundancy: every brick exactly once.
  EXPECT_DOUBLE_EQ(s["points"][1]["metrics"]["redundancy"].get<double>(), 1.0);
}

TEST(Run, SetWithOneValueOnASweptKeyNarrowsTheSweepAndOnAnotherKeyOverridesIt) {
  TempDir dir;
  const json s = run_json(dir, tiny_experiment(), {"--set", "cluster.devices=3", "--set", "camera.frames=2"});
  ASSERT_EQ(s["points"].size(), 1u);
  EXPECT_EQ(s["points"][0]["params"], json({{"cluster.devices", 3}}));
  EXPECT_EQ(s["points"][0]["metrics"]["frames"], 2);
}

TEST(Run, FramesIsShorthandForSettingCameraFrames) {
  TempDir dir;
  const json a = run_json(dir, tiny_experiment(), {"--frames", "3"});
  const json b = run_json(dir, tiny_experiment(), {"--set", "camera.frames=3"});
  EXPECT_EQ(a["points"][0]["metrics"]["frames"], 3);
  EXPECT_EQ(without_wall_times(a), without_wall_times(b));
}

TEST(Run, OneAndTwoThreadsGiveIdenticalSummaries) {
  TempDir dir;
  json e = tiny_experiment();
  e["sweep"]["policy.variant"] = {"standard", "cluster", "no-split"};
  const json one = run_json(dir, e, {"--threads", "1"});
  const json two = run_json(dir, e, {"--threads", "2"});
  EXPECT_EQ(one["points"].size(), 6u);
  EXPECT_EQ(without_wall_times(one), without_wall_times(two));
}

TEST(Run, WithoutJsonStdoutStaysEmptyAndTheTableGoesToStderr) {
  TempDir dir;
  const CommandResult r = run_brickyard({"run", dir.write("exp.json", tiny_experiment().dump())});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("max render ms"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cluster.devices"), std::string::npos) << r.err;
}

TEST(Run, OutWritesSummaryFramesAndResolvedConfiguration) {
  TempDir dir;
  const std::string out = (dir.path() / "result").string();
  const json printed = run_json(dir, tiny_experiment(), {"--out", out});
  const json summary = json::parse(read_file(out + "/summary.json"));
  EXPECT_EQ(summary, printed);

  const auto rows = lines_of(read_file(out + "/frames.csv"));
  ASSERT_EQ(rows.size(), 1u + 2 * 4);  // header + 2 points × 4 frames
  EXPECT_EQ(rows[0].rfind("point,camera_seed,frame,max_render_ms,min_render_ms,frame_ms,jobs,splits", 0), 0u)
      << rows[0];
  EXPECT_NE(rows[0].find(",render_ms_d2"), std::string::npos) << "one column per device of the largest point";
  EXPECT_EQ(rows[1].rfind("0,1,0,", 0), 0u);  // point 0, camera seed 1, frame 0
  EXPECT_EQ(rows[8].rfind("1,1,3,", 0), 0u);
  // A row's max render time is the largest of its per-device times.
  const auto cells = [](const std::string& row) {
    std::vector<std::string> c;
    std::size_t start = 0;
    for (std::size_t comma; (comma = row.find(',', start)) != std::string::npos; start = comma + 1) {
      c.push_back(row.substr(start, comma - start));
    }
    c.push_back(row.substr(start));
    return c;
  };
  const auto header = cells(rows[0]);
  const auto last = cells(rows[8]);
  const auto first_device = std::find(header.begin(), header.end(), "render_ms_d0") - header.begin();
  double largest = 0;
  for (std::size_t c = static_cast<std::size_t>(first_device); c < last.size(); ++c) {
    largest = std::max(largest, std::stod(last[c]));
  }
  EXPECT_DOUBLE_EQ(std::stod(last[3]), largest);

  const json config = json::parse(read_file(out + "/config.json"));
  EXPECT_EQ(config["brickyard_version"], BRICKYARD_VERSION);
  EXPECT_NE(config["command_line"].get<std::string>().find("brickyard run "), std::string::npos);
  EXPECT_FALSE(config["date"].get<std::string>().empty());
  ASSERT_EQ(config["points"].size(), 2u);
  EXPECT_EQ(config["points"][1]["config"]["cluster"]["devices"], 3);
  EXPECT_EQ(config["points"][1]["config"]["scene"]["brick_size"], 32);
  EXPECT_TRUE(config["points"][0]["config"]["policy"].contains("r_ms")) << "defaults are written out";
}

TEST(Run, AResolvedPointConfigurationRunsAgainToTheSameMetrics) {
  TempDir dir;
  const std::string out = (dir.path() / "result").string();
  const json summary = run_json(dir, tiny_experiment(), {"--out", out});
  const json config = json::parse(read_file(out + "/config.json"));
  json again = config["points"][1]["config"];
  again["name"] = "again";
  const json rerun = run_json(dir, again);
  ASSERT_EQ(rerun["points"].size(), 1u);
  json a = summary["points"][1]["metrics"], b = rerun["points"][0]["metrics"];
  a.erase("sim_wall_s");
  b.erase("sim_wall_s");
  EXPECT_EQ(a, b);
}

TEST(Run, OutNeverOverwritesAnEarlierResultWithoutForce) {
  TempDir dir;
  const std::string out = (dir.path() / "result").string();
  const std::string file = dir.write("exp.json", tiny_experiment().dump());
  ASSERT_EQ(run_brickyard({"run", file, "--out", out}).exit_code, 0);
  const std::string before = read_file(out + "/summary.json");
  const std::string line = expect_input_error(run_brickyard({"run", file, "--out", out, "--frames", "2", "--json"}));
  EXPECT_EQ(line, "--out " + out +
                      ": expected a directory without an earlier result, got one with summary.json "
                      "(pass --force to overwrite it)");
  EXPECT_EQ(read_file(out + "/summary.json"), before);
  ASSERT_EQ(run_brickyard({"run", file, "--out", out, "--frames", "2", "--force"}).exit_code, 0);
  EXPECT_EQ(json::parse(read_file(out + "/summary.json"))["points"][0]["metrics"]["frames"], 2);
}

TEST(Run, SigintKeepsThePointsFinishedSoFarAndExits130) {
  TempDir dir;
  json e = tiny_experiment();
  // Point 0 has 3 frames, point 1 has so many that it is still running when the signal comes.
  e["sweep"] = {{"seed", {1, 2}}, {"camera.frames", {3, 50000}}};
  const std::string out = (dir.path() / "result").string();
  const std::string file = dir.write("exp.json", e.dump());
  const CommandResult r =
      run_brickyard({"run", file, "--out", out, "--threads", "1"}, {}, [](int pid, const std::string& err) {
        if (err.find("done (1/") == std::string::npos) return true;
        kill(pid, SIGINT);
        return false;
      });
  EXPECT_EQ(r.exit_code, 130) << r.err;
  const json summary = json::parse(read_file(out + "/summary.json"));
  EXPECT_EQ(summary["interrupted"], true);
  ASSERT_EQ(summary["points"].size(), 1u) << summary.dump();
  EXPECT_EQ(summary["points"][0]["index"], 0);
  EXPECT_EQ(summary["points"][0]["metrics"]["frames"], 3);
  EXPECT_EQ(lines_of(read_file(out + "/frames.csv")).size(), 1u + 3);
  EXPECT_NE(r.err.find("interrupted: 1 of 4 points finished"), std::string::npos) << r.err;
}

// ---- bad input: one line "SOURCE: /pointer: expected …, got …"

struct BadExperiment {
  const char* name;
  const char* patch;  // merged into the tiny experiment (JSON merge patch)
  const char* line;   // the expected error line after "FILE: "
};

class RunBadInput : public ::testing::TestWithParam<BadExperiment> {};

TEST_P(RunBadInput, IsOneLineWithTheFileThePointerAndWhatWasExpected) {
  TempDir dir;
  json e = tiny_experiment();
  e.merge_patch(json::parse(GetParam().patch));
  const std::string file = dir.write("exp.json", e.dump());
  EXPECT_EQ(expect_input_error(run_brickyard({"run", file, "--json"})), file + ": " + GetParam().line);
}

INSTANTIATE_TEST_SUITE_P(
    Run, RunBadInput,
    ::testing::Values(
        BadExperiment{"UnknownKey", R"({"scene": {"brik_size": 32}})",
                      "/scene/brik_size: expected one of volume, voxel_bytes, brick_size, image, fov_deg, step (did "
                      "you mean brick_size?), got the unknown key \"brik_size\""},
        BadExperiment{"UnknownTopLevelKey", R"({"sweeps": {}})",
                      "/sweeps: expected one of name, description, compare, sweep, scene, cluster, policy, camera, "
                      "costs, effects, seed, render (did you mean sweep?), got the unknown key \"sweeps\""},
        BadExperiment{"WrongType", R"({"cluster": {"reserve_mib": "0"}})",
                      "/cluster/reserve_mib: expected an integer in [0, 1099511627776], got \"0\""},
        BadExperiment{"OutOfRange", R"({"scene": {"fov_deg": 0}})",
                      "/scene/fov_deg: expected a number in (0, 179], got 0"},
        BadExperiment{"UnknownVariant", R"({"policy": {"variant": "fast"}})",
                      "/policy/variant: expected one of standard, cluster, no-redundancy, cluster-no-redundancy, "
                      "no-split, cluster-no-split, got \"fast\""},
        BadExperiment{"BadSweepValue", R"({"sweep": {"cluster.devices": [2, 0]}})",
                      "/sweep/cluster.devices/1: expected an integer in [1, 1048576], got 0"},
        BadExperiment{"UnknownSweepKey", R"({"sweep": {"cluster.device": [2]}})",
                      "/sweep/cluster.device: expected a dotted key of the experiment schema (see "
                      "experiments/README.md), such as cluster.devices, got the unknown key \"cluster.device\""},
        BadExperiment{"EmptySweep", R"({"sweep": {"cluster.devices": []}})",
                      "/sweep/cluster.devices: expected a non-empty list, got []"},
        BadExperiment{"UnknownEffect", R"({"effects": ["render", "network"]})",
                      "/effects/1: expected an effect, one of render, image_transfer, compositing, timing_broadcast, "
                      "scheduler_time, brick_upload, estimate_noise, device_speeds, got \"network\""},
        BadExperiment{"UnknownEffectParameter", R"({"effects": [{"name": "compositing", "ns_per_pixel": 1}]})",
                      "/effects/0/ns_per_pixel: expected one of name, ns_per_pixel_layer (did you mean "
                      "ns_per_pixel_layer?), got the unknown key \"ns_per_pixel\""},
        BadExperiment{"MemoryTooSmall", R"({"cluster": {"memory_mib": 1, "reserve_mib": 1}})",
                      "/cluster/memory_mib: expected room for at least one brick of 78608 bytes (0.07 MiB) above the "
                      "reserve of 1 MiB, got 1 MiB (--set cluster.memory_mib=2 or more, or a smaller scene.brick_size) "
                      "(at point 0: cluster.devices=2)"},
        BadExperiment{"SpeedsOfTheWrongLength", R"({"cluster": {"speeds": [1, 2, 3]}, "effects": ["device_speeds"]})",
                      "/cluster/speeds: expected no speeds or 2 (one per device), got 3 (at point 0: "
                      "cluster.devices=2)"}),
    [](const ::testing::TestParamInfo<BadExperiment>& p) { return std::string(p.param.name); });

TEST(Run, AMissingTraceFileNamesTheKeyAndThePathResolvedAgainstTheExperiment) {
  TempDir dir;
  json e = tiny_experiment();
  e["costs"] = {{"source", "trace"}, {"trace", "missing.trace"}};
  const std::string file = dir.write("exp.json", e.dump());
  const std::string line = expect_input_error(run_brickyard({"run", file, "--json"}));
  const std::string resolved = (dir.path() / "missing.trace").string();
  EXPECT_EQ(line, file + ": /costs/trace: expected an existing trace file, got \"" + resolved +
                      "\" (no such file) (at point 0: cluster.devices=2)");
}

TEST(Run, FramesAndSeedsBeyondWhatATraceHoldsNameTheOptionThatAskedForThem) {
  const std::string file = std::string(BRICKYARD_SOURCE_DIR) + "/experiments/table1-trace.json";
  EXPECT_EQ(expect_input_error(run_brickyard({"run", file, "--seeds", "3"})),
            "--seeds: expected 1 as in the trace " + std::string(BRICKYARD_SOURCE_DIR) +
                "/data/trace-352.bytrace (its one camera path; for several, a cost rung fitted to it by brickyard "
                "calibrate, as experiments/table1-h100-paths.json does), got 2 among the camera seeds (at point 0: "
                "policy.variant=standard, cluster.devices=8)");
  EXPECT_EQ(expect_input_error(run_brickyard({"run", file, "--frames", "5001"})),
            "--frames: expected at most 5000 as in the trace " + std::string(BRICKYARD_SOURCE_DIR) +
                "/data/trace-352.bytrace, got 5001 (at point 0: policy.variant=standard, cluster.devices=8)");
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

TEST(Run, ASweepOfManyCameraPathsHoldsOnlyAFewPathsCostsAtATime) {
  // Each camera.seed is its own path with its own model costs (about 2.5 MB here). Before the runner released them
  // path by path, these 600 seeds of one frame took about 1.5 GB (1.04 GB with AddressSanitizer); now 49 MB (326 MB).
  const CommandResult r = run_brickyard({"run", "--set", "camera.seed=1:600", "--frames", "1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(parse_stdout<json>(r)["points"].size(), 600u);
  rusage usage{};
  ASSERT_EQ(getrusage(RUSAGE_CHILDREN, &usage), 0);
  // AddressSanitizer keeps freed memory in its quarantine (256 MB) and adds shadow memory.
  const long bound_mib = kAddressSanitizer ? 550 : 300;
  EXPECT_LT(usage.ru_maxrss, bound_mib * 1024) << "KB, the largest child's resident set";
}

TEST(Run, ASweepOfManyBrickSizesHoldsOnlyAFewScenesCostsAtATime) {
  // Each brick size has its own model costs on the same path (about 20–45 MB each at 1000 frames). Before the runner
  // grouped the tasks by scene as by path, these 10 brick sizes took 427 MB at once; now 196 MB.
  const CommandResult r =
      run_brickyard({"run", "--set", "scene.brick_size=224:512:32", "--frames", "1000", "--threads", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(parse_stdout<json>(r)["points"].size(), 10u);
  if (kAddressSanitizer) GTEST_SKIP() << "the bound is for a build without AddressSanitizer's quarantine";
  rusage usage{};
  ASSERT_EQ(getrusage(RUSAGE_CHILDREN, &usage), 0);
  EXPECT_LT(usage.ru_maxrss, 300 * 1024) << "KB, the largest child's resident set";
}

TEST(Run, PointsOfManyPathsAndScenesGiveWhatEachGivesAlone) {
  // The runner groups a sweep's points by camera path and scene; each point's metrics stay its own.
  TempDir dir;
  json e = tiny_experiment();
  e["camera"]["frames"] = 4;
  e["sweep"] = {
      {"policy.variant", {"standard", "no-redundancy"}}, {"camera.seed", {3, 1, 2}}, {"scene.brick_size", {32, 16}}};
  const json all = run_json(dir, e, {"--threads", "2"});
  ASSERT_EQ(all["points"].size(), 12u);
  for (const json& p : all["points"]) {
    json one = tiny_experiment();
    one["camera"]["frames"] = 4;
    one["policy"]["variant"] = p["params"]["policy.variant"];
    one["camera"]["seed"] = p["params"]["camera.seed"];
    one["scene"]["brick_size"] = p["params"]["scene.brick_size"];
    one.erase("sweep");
    const json alone = run_json(dir, one, {"--threads", "1"});
    EXPECT_EQ(p["metrics"]["mean_max_render_ms"], alone["points"][0]["metrics"]["mean_max_render_ms"]) << p["params"];
    EXPECT_EQ(p["metrics"]["events"], alone["points"][0]["metrics"]["events"]) << p["params"];
  }
}

TEST(Run, AMissingExperimentFileIsOneLineNamingIt) {
  const std::string line = expect_input_error(run_brickyard({"run", "/nonexistent/exp.json"}));
  EXPECT_EQ(line, "/nonexistent/exp.json: cannot open the file (expected a readable JSON file)");
}

TEST(Run, SetErrorsNameTheOptionAndKeyInsteadOfTheFile) {
  TempDir dir;
  const std::string file = dir.write("exp.json", tiny_experiment().dump());
  EXPECT_EQ(expect_input_error(run_brickyard({"run", file, "--set", "cluster.devices=0"})),
            "--set cluster.devices: expected an integer in [1, 1048576], got 0");
  EXPECT_EQ(expect_input_error(run_brickyard({"run", file, "--set", "scene.brik_size=3"})),
            "--set scene.brik_size: expected a dotted key of the experiment schema (see experiments/README.md), such "
            "as scene.brick_size, got the unknown key \"scene.brik_size\"");
  EXPECT_EQ(expect_input_error(run_brickyard({"run", file, "--set", "policy.variant=fast"})),
            "--set policy.variant: expected one of standard, cluster, no-redundancy, cluster-no-redundancy, no-split, "
            "cluster-no-split, got \"fast\"");
  EXPECT_EQ(expect_input_error(run_brickyard({"run", file, "--set", "cluster.devices"})),
            "--set cluster.devices: expected KEY=VALUE[,VALUE...], got no KEY=");
}

// Review regressions: "[2" left no value and crashed on front(); 1e400 escaped as an internal error.
TEST(Run, SetWithUnbalancedBracketsIsOneLine) {
  TempDir dir;
  const std::string line = expect_input_error(
      run_brickyard({"run", dir.write("exp.json", tiny_experiment().dump()), "--set", "cluster.devices=[2", "--json"}));
  EXPECT_EQ(line, "--set cluster.devices: expected KEY=VALUE[,VALUE...] with balanced brackets and quotes, got '[2'");
}

TEST(Run, SetWithANumberBeyondDoubleRangeIsATypeError) {
  TempDir dir;
  const std::string line = expect_input_error(
      run_brickyard({"run", dir.write("exp.json", tiny_experiment().dump()), "--set", "cluster.devices=1e400"}));
  EXPECT_EQ(line, "--set cluster.devices: expected an integer in [1, 1048576], got \"1e400\"");
}

TEST(Run, ADuplicateKeyInTheExperimentIsRefused) {
  TempDir dir;
  const std::string file =
      dir.write("exp.json", R"({"name":"a","camera":{"frames":2,"frames":3},"scene":{"volume":64,"brick_size":32}})");
  const std::string line = expect_input_error(run_brickyard({"run", file, "--json"}));
  EXPECT_EQ(line, file + ": /camera/frames: expected every key once, got \"frames\" twice");
}

TEST(Run, AnOutDirectoryThatCannotBeMadeFailsBeforeAnyPointRuns) {
  TempDir dir;
  const std::string blocker = dir.write("file", "x");
  const std::string out = blocker + "/sub";
  const std::string line = expect_input_error(
      run_brickyard({"run", dir.write("exp.json", tiny_experiment().dump()), "--out", out, "--json"}));
  EXPECT_EQ(line, "--out " + out + ": expected a directory to make in an existing one, got " + blocker +
                      ", which is no directory");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Run, SeedsRepeatEveryPointOnSeveralCameraPathsAndReportTheMeanAndItsInterval) {
  TempDir dir;
  const std::string out = (dir.path() / "seeds").string();
  const json s = run_json(dir, tiny_experiment(), {"--seeds", "3", "--set", "camera.seed=5", "--out", out});
  ASSERT_EQ(s["points"].size(), 2u);
  for (const json& p : s["points"]) {
    EXPECT_EQ(p["camera_seeds"], json({5, 6, 7}));
    ASSERT_EQ(p["per_seed"].size(), 3u);
    std::vector<double> v;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(p["per_seed"][k]["camera_seed"], 5 + k);
      v.push_back(p["per_seed"][k]["metrics"]["mean_max_render_ms"].get<double>());
    }
    // By hand: the mean, and t(0.975, 2 dof) = 4.302653 (published table) times s / sqrt(3).
    const double mean = (v[0] + v[1] + v[2]) / 3;
    const double sd =
        std::sqrt(((v[0] - mean) * (v[0] - mean) + (v[1] - mean) * (v[1] - mean) + (v[2] - mean) * (v[2] - mean)) / 2);
    EXPECT_NEAR(p["metrics"]["mean_max_render_ms"].get<double>(), mean, 1e-12 * mean);
    EXPECT_NEAR(p["metrics_ci95"]["mean_max_render_ms"].get<double>(), 4.302653 * sd / std::sqrt(3.0), 1e-6 * mean);
    EXPECT_GT(sd, 0) << "three camera paths of one scene give three different means";
  }
  const auto rows = lines_of(read_file(out + "/frames.csv"));
  ASSERT_EQ(rows.size(), 1u + 2 * 3 * 4);                // header + 2 points × 3 seeds × 4 frames
  EXPECT_EQ(rows[5].rfind("0,6,0,", 0), 0u) << rows[5];  // point 0, its second seed, frame 0
  // One seed: no interval, and per_seed is the point's own metrics.
  const json one = run_json(dir, tiny_experiment());
  EXPECT_FALSE(one["points"][0].contains("metrics_ci95"));
  EXPECT_EQ(one["points"][0]["per_seed"][0]["metrics"], one["points"][0]["metrics"]);
}

}  // namespace
}  // namespace brickyard
