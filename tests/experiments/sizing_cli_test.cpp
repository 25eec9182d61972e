// Sizing a cluster from the command line: `brickyard run` without a file, ranges in --set, --pivot, the line that
// names the cost model, r and the effects, the frame-time parts and bytes per frame, and memory errors that say
// where the memory came from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#include "experiments/results.hpp"

namespace brickyard {
namespace {

using json = nlohmann::ordered_json;
using testing::expect_input_error;
using testing::lines_of;
using testing::parse_stdout;
using testing::read_file;
using testing::run_brickyard;
using testing::TempDir;

// 64³ voxels in 32³ bricks (8 bricks), a 32² image, a few frames: milliseconds per point.
const char* const kTiny = R"({
  "name": "tiny",
  "scene": {"volume": 64, "brick_size": 32, "image": [32, 32]},
  "cluster": {"memory_mib": 1, "reserve_mib": 0},
  "camera": {"frames": 4}
})";

std::vector<json> values_of(const json& summary, const std::string& key) {
  std::vector<json> out;
  for (const auto& p : summary["points"]) out.push_back(p["params"][key]);
  return out;
}

TEST(Sizing, RunWithoutAFileRunsTheDefaultsOfAnEmptyFile) {
  const json s = parse_stdout<json>(run_brickyard({"run", "--frames", "2", "--json"}));
  EXPECT_EQ(s["experiment"], "defaults");
  ASSERT_EQ(s["points"].size(), 1U);
  EXPECT_EQ(s["points"][0]["costs"]["model"], "fitted");
  EXPECT_EQ(s["points"][0]["metrics"]["frames"], 2);
  // 27 bricks of 352³ on 8 devices of 10 (README, Defaults): a redundancy of 80 / 27.
  EXPECT_DOUBLE_EQ(s["points"][0]["metrics"]["redundancy"].get<double>(), 80.0 / 27.0);
}

TEST(Sizing, SetRangesSweepEveryIntegerOrEveryStep) {
  TempDir dir;
  const std::string file = dir.write("exp.json", kTiny);
  const json a = parse_stdout<json>(run_brickyard({"run", file, "--set", "cluster.devices=2:4", "--json"}));
  EXPECT_EQ(values_of(a, "cluster.devices"), (std::vector<json>{2, 3, 4}));
  const json b = parse_stdout<json>(run_brickyard({"run", file, "--set", "cluster.devices=2:7:2", "--json"}));
  EXPECT_EQ(values_of(b, "cluster.devices"), (std::vector<json>{2, 4, 6}));
  const json c = parse_stdout<json>(run_brickyard({"run", file, "--set", "cluster.devices=2:3,8", "--json"}));
  EXPECT_EQ(values_of(c, "cluster.devices"), (std::vector<json>{2, 3, 8}));
}

TEST(Sizing, AMalformedRangeIsOneLineNamingTheKey) {
  for (const std::string range : {"5:2", "2:8:0", "2:", "1:2:3:4"}) {
    const std::string line = expect_input_error(run_brickyard({"run", "--set", "cluster.devices=" + range}));
    EXPECT_EQ(line,
              "--set cluster.devices: expected a range A:B or A:B:STEP of integers with A <= B and STEP >= 1, "
              "got " +
                  range);
  }
}

// The grid's cells are the summary's metric (printed with 3 decimals), the best of each row marked; the test finds
// each row's minimum from the JSON summary itself.
TEST(Sizing, PivotPrintsTheMetricAsAGridWithTheSmallestOfEachRowMarked) {
  TempDir dir;
  const std::string file = dir.write("exp.json", kTiny);
  const auto r = run_brickyard({"run", file, "--set", "cluster.devices=2:3", "--set", "scene.brick_size=16,32", "--set",
                                "cluster.memory_mib=2", "--pivot", "cluster.devices,scene.brick_size", "--json"});
  const json s = parse_stdout<json>(r);
  ASSERT_EQ(s["points"].size(), 4U);
  const auto lines = lines_of(r.err);
  const auto title = std::find_if(lines.begin(), lines.end(), [](const std::string& l) {
    return l.starts_with("mean_max_render_ms by cluster.devices (rows) and scene.brick_size (columns)");
  });
  ASSERT_NE(title, lines.end()) << r.err;
  ASSERT_GE(lines.end() - title, 4);
  EXPECT_NE(title[1].find("16"), std::string::npos);
  for (int row = 0; row < 2; ++row) {
    const double a = s["points"][2 * row]["metrics"]["mean_max_render_ms"].get<double>();      // brick 16
    const double b = s["points"][2 * row + 1]["metrics"]["mean_max_render_ms"].get<double>();  // brick 32
    std::ostringstream want;
    want.setf(std::ios::fixed);
    want.precision(3);
    want << (a <= b ? a : b) << "*";
    const std::string& line = title[2 + row];
    EXPECT_TRUE(line.starts_with(std::to_string(row + 2))) << line;
    EXPECT_NE(line.find(want.str()), std::string::npos) << line << " lacks " << want.str();
    EXPECT_EQ(std::count(line.begin(), line.end(), '*'), 1) << line;
  }
}

TEST(Sizing, PivotNeedsTwoSweptKeysAndAKnownMetric) {
  TempDir dir;
  const std::string file = dir.write("exp.json", kTiny);
  EXPECT_EQ(expect_input_error(run_brickyard(
                {"run", file, "--set", "cluster.devices=2:3", "--pivot", "cluster.devices,scene.brick_size"})),
            "--pivot: expected two different swept keys ROWS,COLUMNS (swept: cluster.devices), got "
            "'cluster.devices,scene.brick_size'");
  const std::string line =
      expect_input_error(run_brickyard({"run", file, "--set", "cluster.devices=2:3", "--set", "seed=1,2", "--pivot",
                                        "cluster.devices,seed", "--metric", "mean_render"}));
  EXPECT_TRUE(line.starts_with("--metric: expected one of mean_max_render_ms, ")) << line;
  EXPECT_TRUE(line.ends_with(", got 'mean_render'")) << line;
}

TEST(Sizing, TheTableNamesTheCostModelRAndTheEffects) {
  TempDir dir;
  const std::string file = dir.write("exp.json", kTiny);
  const auto fitted = run_brickyard({"run", file});
  EXPECT_NE(fitted.err.find("costs: model fitted (NVIDIA H100 80GB HBM3: alpha 3.3954e-09 ms/sample, beta 0 ms/ray, "
                            "gamma 0.042554 ms/job); r 0.203 ms; effects: render"),
            std::string::npos)
      << fitted.err;
  const auto paper = run_brickyard({"run", file, "--set", "costs.model=gtx285", "--set", "effects=[\"compositing\"]"});
  EXPECT_NE(paper.err.find("costs: model gtx285 (NVIDIA GeForce GTX 285 (assumed): alpha 1e-06 ms/sample, beta 1e-05 "
                           "ms/ray, gamma 0.2 ms/job); r 5 ms; effects: render, compositing"),
            std::string::npos)
      << paper.err;
}

// The parts of the frame time add up to it, and bytes per frame is the mean of frames.csv's bytes_moved column.
TEST(Sizing, TheSummaryBreaksTheFrameTimeIntoPartsAndCountsBytesPerFrame) {
  TempDir dir;
  const std::string file = dir.write("exp.json", kTiny);
  const auto r = run_brickyard({"run", file, "--set", "cluster.devices=3", "--set",
                                R"(effects=["image_transfer","compositing","timing_broadcast","scheduler_time"])",
                                "--out", (dir.path() / "out").string(), "--json"});
  const json s = parse_stdout<json>(r);
  const json& m = s["points"][0]["metrics"];
  double sum = 0;
  for (const char* part : {"frame_schedule_ms", "frame_render_ms", "frame_upload_wait_ms", "frame_transfer_ms",
                           "frame_composite_ms", "frame_broadcast_ms"}) {
    ASSERT_TRUE(m.contains(part)) << part;
    EXPECT_GE(m[part].get<double>(), 0) << part;
    sum += m[part].get<double>();
  }
  EXPECT_NEAR(sum, m["mean_frame_ms"].get<double>(), 1e-12 * m["mean_frame_ms"].get<double>());
  EXPECT_GT(m["frame_transfer_ms"].get<double>(), 0);
  const auto rows = lines_of(read_file(dir.path() / "out" / "frames.csv"));
  ASSERT_EQ(rows.size(), 5U);  // the header and 4 frames
  double bytes = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    std::stringstream row(rows[i]);
    std::string cell;
    for (int column = 0; column <= 9; ++column) std::getline(row, cell, ',');  // bytes_moved is column 9
    bytes += std::stod(cell);
  }
  EXPECT_DOUBLE_EQ(m["bytes_moved_per_frame"].get<double>(), bytes / 4);
}

TEST(Sizing, WithoutEffectsTheFramesRenderPartIsTheLargestRenderTime) {
  TempDir dir;
  const json s = parse_stdout<json>(run_brickyard({"run", dir.write("exp.json", kTiny), "--json"}));
  const json& m = s["points"][0]["metrics"];
  EXPECT_DOUBLE_EQ(m["frame_render_ms"].get<double>(), m["mean_max_render_ms"].get<double>());
  EXPECT_EQ(m["frame_transfer_ms"], 0.0);
  EXPECT_EQ(m["bytes_moved_per_frame"], 0.0);
}

// 2 devices of the default 1 GiB hold 10 bricks of 354³ × 2 bytes (88,723,728 bytes) each, 20 of the 27; each needs
// 14: 14 × 88,723,728 bytes = 1184.6 MiB, + the 128 MiB reserve = 1313 MiB (by hand).
TEST(Sizing, AMemoryRefusedForTheDeviceCountSaysItIsTheDefaultAndWhatWouldFit) {
  const std::string line = expect_input_error(run_brickyard({"run", "--set", "cluster.devices=2:3"}));
  EXPECT_EQ(line,
            "(defaults): /cluster/memory_mib: expected room for each of the 27 bricks at least once (or the "
            "brick_upload effect), got room for 20 on 2 devices (cluster.memory_mib: the default, which no file, "
            "sweep or --set writes; --set cluster.memory_mib=1313 or more, more devices or the brick_upload effect) "
            "(at point 0: cluster.devices=2)");
}

TEST(Sizing, AMemoryRefusedForTheBrickSizeSaysWhatWouldFit) {
  TempDir dir;
  const std::string file = dir.write("exp.json", kTiny);
  // One brick of 64³ (+ ghosts, 66³ × 2 bytes = 574,992 bytes) needs 1 MiB (0.55 MiB, rounded up) above the 1 MiB
  // reserve: 2 MiB. The memory is the file's, and the error is at its key there.
  const std::string line = expect_input_error(
      run_brickyard({"run", file, "--set", "scene.brick_size=64", "--set", "cluster.reserve_mib=1"}));
  EXPECT_EQ(line, file +
                      ": /cluster/memory_mib: expected room for at least one brick of 574992 bytes (0.55 MiB) above "
                      "the reserve of 1 MiB, got 1 MiB (--set cluster.memory_mib=2 or more, or a smaller "
                      "scene.brick_size)");
}

// As run refuses it (1313 MiB: computed by hand above; 27 bricks on 4 devices need 7 each).
TEST(Sizing, DistributeRefusesWhereABrickWouldLieOnNoDevice) {
  EXPECT_EQ(expect_input_error(run_brickyard({"distribute", "--volume", "1024", "--brick-size", "352", "--devices", "2",
                                              "--memory-mib", "1024", "--json"})),
            "brickyard distribute: expected room for each of the 27 bricks at least once, got room for 20 on 2 devices "
            "of 10 bricks (--memory-mib 1313 or more, or more --devices)");
  EXPECT_EQ(expect_input_error(run_brickyard({"distribute", "--volume", "1024", "--brick-size", "352", "--devices", "4",
                                              "--bricks-per-device", "6"})),
            "brickyard distribute: expected room for each of the 27 bricks at least once, got room for 24 on 4 devices "
            "of 6 bricks (--bricks-per-device 7 or more, or more --devices)");
}

TEST(Sizing, DistributeAndScheduleTablesNameTheirUnits) {
  const auto d = run_brickyard(
      {"distribute", "--volume", "1024", "--brick-size", "352", "--devices", "4", "--memory-mib", "1024"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_NE(d.err.find("27 bricks of 352^3 voxels (88723728 bytes each with ghost voxels)"), std::string::npos)
      << d.err;
  EXPECT_NE(d.err.find("min distance (brick edges)"), std::string::npos) << d.err;
  const auto s =
      run_brickyard({"schedule", "--input", std::string(BRICKYARD_SOURCE_DIR) + "/experiments/examples/jobs.json"});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  for (const char* unit : {"cost ms", "load ms", "speed (relative)"}) {
    EXPECT_NE(s.err.find(unit), std::string::npos) << unit << " in " << s.err;
  }
  EXPECT_NE(s.err.find(" ms, lower bound "), std::string::npos) << s.err;
}

TEST(Sizing, RenderFrameRefusesAnOutputThatIsNotAPng) {
  TempDir dir;
  const std::string out = (dir.path() / "frame.jpg").string();
  EXPECT_EQ(expect_input_error(run_brickyard({"render-frame", "--backend", "cpu", "--volume", "32", "--brick-size",
                                              "16", "--image", "16", "--out", out})),
            "--out: expected a file name ending in .png (render-frame writes PNG), got '" + out + "'");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Sizing, RenderFrameOnTheCpuUsesEveryCoreAndSaysHowFarItIs) {
  TempDir dir;
  const std::string out = (dir.path() / "frame.png").string();
  const auto r = run_brickyard({"render-frame", "--backend", "cpu", "--volume", "32", "--brick-size", "16", "--image",
                                "16", "--out", out, "--json"});
  const json doc = parse_stdout<json>(r);
  const unsigned cores = std::max(1U, std::thread::hardware_concurrency());
  EXPECT_EQ(doc["threads"], cores);
  EXPECT_GT(doc["samples"].get<std::int64_t>(), 0);
  EXPECT_NE(r.err.find("cpu reference on " + std::to_string(cores) + " threads: 8 bricks, "), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("8/8 bricks"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;  // a 32³ frame takes far less than a minute
}

TEST(Sizing, EveryMetricOfTheSummaryIsDocumentedInTheReadme) {
  std::ifstream in(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/README.md");
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(readme.empty());
  for (const auto& name : metric_names()) EXPECT_NE(readme.find("`" + name + "`"), std::string::npos) << name;
}

TEST(Sizing, ThreadsDefaultToTheMachinesCores) {
  TempDir dir;
  const auto r = run_brickyard({"run", dir.write("exp.json", kTiny), "--out", (dir.path() / "out").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json config = json::parse(read_file(dir.path() / "out" / "config.json"));
  EXPECT_EQ(config["threads"], std::max(1U, std::thread::hardware_concurrency()));
}

}  // namespace
}  // namespace brickyard
