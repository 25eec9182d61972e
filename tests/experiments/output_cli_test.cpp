// Output files of trace, render-frame, calibrate and run: checked before the work, never the input, never an
// earlier file without --force, never a partial file left behind; and bad values of the GPU half's scene options.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace brickyard::testing {
namespace {

namespace fs = std::filesystem;
using Args = std::vector<std::string>;

// --image last: GpuSceneBadValue drops it where a case gives its own.
const Args kTinyScene{"--backend", "cpu", "--volume", "16", "--brick-size", "8", "--image", "8"};

Args with(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The names in `dir`, to see that a failed command left nothing behind.
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// A tiny trace captured with the CPU reference raycaster.
std::string tiny_trace(const TempDir& dir) {
  const CommandResult r =
      run_brickyard(with(with({"trace"}, kTinyScene), {"--frames", "4", "--min-edge", "2", "--out", "t.bytrace"}),
                    dir.path().string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return (dir.path() / "t.bytrace").string();
}

TEST(CalibrateOut, RefusesItsOwnInputEvenWithForceAndLeavesItWhole) {
  const TempDir dir;
  const std::string trace = tiny_trace(dir);
  const std::string before = read_file(trace);
  const std::string line = expect_input_error(
      run_brickyard({"calibrate", "--trace", trace, "--frames", "2", "--heldout", "1", "--out", trace, "--force"}));
  EXPECT_NE(line.find("expected a file other than the input"), std::string::npos) << line;
  EXPECT_EQ(read_file(trace), before);
}

TEST(CalibrateOut, AnExistingFileNeedsForceAndIsThenReplacedWhole) {
  const TempDir dir;
  const std::string trace = tiny_trace(dir);
  const std::string out = dir.write("fit.json", "keep me");
  const Args args{"calibrate", "--trace", trace, "--frames", "2", "--heldout", "1", "--out", out};
  const std::string line = expect_input_error(run_brickyard(args));
  EXPECT_NE(line.find("the file exists (pass --force to overwrite it)"), std::string::npos) << line;
  EXPECT_EQ(read_file(out), "keep me");
  const CommandResult r = run_brickyard(with(args, {"--force"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(read_file(out));
  EXPECT_TRUE(doc.contains("recommended"));
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"fit.json", "t.bytrace"}));  // no partial file
}

TEST(CalibrateOut, AMissingFolderIsRefusedBeforeTheReport) {
  const TempDir dir;
  const std::string trace = tiny_trace(dir);
  const std::string line = expect_input_error(
      run_brickyard({"calibrate", "--trace", trace, "--out", (dir.path() / "no" / "such" / "x.json").string()}));
  EXPECT_NE(line.find("expected a file in an existing directory"), std::string::npos) << line;
}

TEST(RenderFrameOut, AnExistingPngNeedsForce) {
  const TempDir dir;
  const std::string png = dir.write("f.png", "keep me");
  const Args args = with(with({"render-frame"}, kTinyScene), {"--out", png});
  expect_input_error(run_brickyard(args));
  EXPECT_EQ(read_file(png), "keep me");
  const CommandResult r = run_brickyard(with(args, {"--force"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(png).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"f.png"}));
}

TEST(CalibrateOut, ANewFileGetsTheUsualPermissionsAndALinkIsWrittenThrough) {
  const TempDir dir;
  const std::string trace = tiny_trace(dir);
  const Args fit{"calibrate", "--trace", trace, "--frames", "2", "--heldout", "1", "--out"};
  ASSERT_EQ(run_brickyard(with(fit, {(dir.path() / "new.json").string()})).exit_code, 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(static_cast<unsigned>(fs::status(dir.path() / "new.json").permissions() & fs::perms::all),
            0666u & ~static_cast<unsigned>(mask));
  // A link to an existing file: the file is replaced, the link stays a link.
  const std::string real = dir.write("real.json", "old");
  fs::create_symlink("real.json", dir.path() / "link.json");
  ASSERT_EQ(run_brickyard(with(fit, {(dir.path() / "link.json").string(), "--force"})).exit_code, 0);
  EXPECT_TRUE(fs::is_symlink(dir.path() / "link.json"));
  EXPECT_TRUE(nlohmann::json::parse(read_file(real)).contains("recommended"));
  // A dangling link: the file it names is made.
  fs::create_symlink("made.json", dir.path() / "dangling.json");
  ASSERT_EQ(run_brickyard(with(fit, {(dir.path() / "dangling.json").string()})).exit_code, 0);
  EXPECT_TRUE(fs::is_symlink(dir.path() / "dangling.json"));
  EXPECT_TRUE(nlohmann::json::parse(read_file(dir.path() / "made.json")).contains("recommended"));
  // A link to the input is the input.
  fs::create_symlink(trace, dir.path() / "trace-link.bytrace");
  expect_input_error(run_brickyard(with(fit, {(dir.path() / "trace-link.bytrace").string(), "--force"})));
}

TEST(CalibrateOut, ASpecialFileIsRefusedAndLeftAlone) {
  const TempDir dir;
  const std::string trace = tiny_trace(dir);
  const fs::path fifo = dir.path() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string line = expect_input_error(run_brickyard(
      {"calibrate", "--trace", trace, "--frames", "2", "--heldout", "1", "--out", fifo.string(), "--force"}));
  EXPECT_NE(line.find("expected a regular file, got a special file"), std::string::npos) << line;
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST(RenderFrameOut, TheVolumeFileAndADetachedHeadersDataFileAreInputs) {
  const TempDir dir;
  const std::string raw = dir.write("v_8x8x8_uint8.raw", std::string(512, '\x40'));
  const std::string nhdr = dir.write("v.nhdr",
                                     "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n"
                                     "data file: v_8x8x8_uint8.raw\n");
  for (const std::string& volume : {raw, nhdr}) {
    const std::string line =
        expect_input_error(run_brickyard({"render-frame", "--backend", "cpu", "--volume-file", volume, "--brick-size",
                                          "4", "--image", "8", "--out", raw, "--force"}));
    EXPECT_NE(line.find("expected a file other than the input"), std::string::npos) << line;
    EXPECT_EQ(read_file(raw), std::string(512, '\x40'));
  }
  const CommandResult ok = run_brickyard({"render-frame", "--backend", "cpu", "--volume-file", nhdr, "--brick-size",
                                          "4", "--image", "8", "--out", (dir.path() / "f.png").string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

struct BadOut {
  std::string name;
  std::string out;  // relative to a fresh directory
  std::string message;
};

void PrintTo(const BadOut& c, std::ostream* os) { *os << c.name; }

class RenderFrameBadOut : public ::testing::TestWithParam<BadOut> {};

// Before rendering (render-frame exited 1 after rendering before), one line, exit 2, nothing made.
TEST_P(RenderFrameBadOut, IsOneLineAndLeavesNothing) {
  const TempDir dir;
  fs::create_directory(dir.path() / "sub");
  const std::string line = expect_input_error(
      run_brickyard(with(with({"render-frame"}, kTinyScene), {"--out", GetParam().out}), dir.path().string()));
  EXPECT_NE(line.find(GetParam().message), std::string::npos) << line;
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"sub"}));
}

INSTANTIATE_TEST_SUITE_P(Cases, RenderFrameBadOut,
                         ::testing::Values(BadOut{"MissingFolder", "no/such/f.png",
                                                  "expected a file in an existing directory"},
                                           BadOut{"ADirectory", "sub", "expected a file, got a directory"},
                                           BadOut{"Empty", "", "expected a file name, got an empty one"},
                                           BadOut{"AnOption", "--json", "got '--json', an option? (write ./--json"},
                                           BadOut{"ANameTooLong", std::string(300, 'f') + ".png",
                                                  "expected a file name of at most 255 bytes, got one of 304"}),
                         [](const auto& p) { return p.param.name; });

TEST(TraceOut, AMissingFolderIsRefusedBeforeTheCapture) {
  const TempDir dir;
  const CommandResult r = run_brickyard(
      with(with({"trace"}, kTinyScene), {"--frames", "4", "--out", (dir.path() / "no" / "t.bytrace").string()}));
  const std::string line = expect_input_error(r);  // one line: no progress of a capture before it
  EXPECT_NE(line.find("expected a file in an existing directory"), std::string::npos) << line;
}

struct BadScene {
  std::string name;
  Args args;
  std::string message;
};

void PrintTo(const BadScene& c, std::ostream* os) { *os << c.name; }

class GpuSceneBadValue : public ::testing::TestWithParam<BadScene> {};

TEST_P(GpuSceneBadValue, IsOneLineNamingTheOption) {
  const TempDir dir;
  dir.write("v_8x8x8_uint8.raw", std::string(512, '\x10'));
  // The scene's own image size unless the case gives one (an option may be given once).
  Args scene = kTinyScene;
  if (std::find(GetParam().args.begin(), GetParam().args.end(), "--image") != GetParam().args.end()) {
    scene.resize(scene.size() - 2);
  }
  const std::string line = expect_input_error(
      run_brickyard(with(with({"render-frame", "--out", "f.png"}, scene), GetParam().args), dir.path().string()));
  EXPECT_EQ(line.rfind(GetParam().message, 0), 0u) << line;
  EXPECT_FALSE(fs::exists(dir.path() / "f.png"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, GpuSceneBadValue,
    ::testing::Values(
        BadScene{"BackgroundAboveOne", {"--background", "2,0,0"}, "--background: expected r,g,b with each in [0, 1]"},
        BadScene{"BackgroundNegative", {"--background", "-1,0,0"}, "--background: expected r,g,b with each in [0, 1]"},
        BadScene{"ErtAboveOne", {"--ert", "1.5"}, "--ert: expected an opacity in (0, 1]"},
        BadScene{"ImageWithASpace", {"--image", " 32"}, "--image: expected N or W,H"},
        BadScene{"ImageWithAPlus", {"--image", "+32"}, "--image: expected N or W,H"},
        BadScene{"ImageWithJunk", {"--image", "32,16x"}, "--image: expected N or W,H"},
        BadScene{"TinyStep", {"--step", "1e-300"}, "--step: expected a number >= 0.001"},
        BadScene{"HugeStep", {"--step", "2000"}, "--step: expected voxels in [0.001, 1000]"},
        BadScene{"VolumeWithAVolumeFile", {"--volume-file", "v_8x8x8_uint8.raw"}, "--volume: expected no procedural"},
        BadScene{"FramesOfAPath", {"--frames", "3"}, "--frames: expected no frame count"},
        BadScene{"FrameAndEye", {"--frame", "2", "--eye", "-20,8,8", "--focus", "8,8,8"}, "--frame: expected either"}),
    [](const auto& p) { return p.param.name; });

TEST(RunOut, AnEmptyOutIsRefusedRatherThanWritingNothing) {
  const TempDir dir;
  const std::string file = dir.write("e.json", "{}");
  const std::string line = expect_input_error(run_brickyard({"run", file, "--frames", "2", "--out", ""}));
  EXPECT_NE(line.find("--out: expected a file name, got an empty one"), std::string::npos) << line;
}

TEST(RunOut, ATraceOfAnotherSceneIsRefusedAtItsKeyBeforeAnyPointRunsOrOutIsMade) {
  const TempDir dir;
  const fs::path out = dir.path() / "result";
  const CommandResult r = run_brickyard({"run", std::string(BRICKYARD_SOURCE_DIR) + "/experiments/table1-trace.json",
                                         "--frames", "2", "--set", "scene.brick_size=256", "--out", out.string()});
  const std::string line = expect_input_error(r);
  EXPECT_NE(line.find("--set scene.brick_size: expected 352 as in the trace "), std::string::npos) << line;
  EXPECT_FALSE(fs::exists(out));
}

TEST(RunSweep, KeysThatHoldOneAnotherAreRefused) {
  const TempDir dir;
  const std::string file =
      dir.write("e.json", R"({"sweep": {"cluster.devices": [4, 8], "cluster": [{"devices": 2, "memory_mib": 4096}]}})");
  const std::string line = expect_input_error(run_brickyard({"run", file, "--frames", "2"}));
  EXPECT_NE(line.find("expected keys that do not write a swept key (cluster.devices"), std::string::npos) << line;
  const std::string set_line =
      expect_input_error(run_brickyard({"run", std::string(BRICKYARD_SOURCE_DIR) + "/experiments/table1.json",
                                        "--frames", "2", "--set", R"(cluster={"devices":2,"memory_mib":4096})"}));
  EXPECT_EQ(set_line.rfind("--set cluster: expected keys that do not write a swept key (cluster.devices", 0), 0u)
      << set_line;
}

TEST(RunSweep, ASectionSweepThatLeavesAKeyAloneLetsASetWriteIt) {
  // hetero.json sweeps `cluster` with values that name speeds and memory, not reserve_mib.
  const CommandResult r = run_brickyard({"run", std::string(BRICKYARD_SOURCE_DIR) + "/experiments/hetero.json",
                                         "--frames", "2", "--set", "cluster.reserve_mib=256", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The document is kept: a range-for over parse(...)["points"] reads the parsed temporary after it is destroyed.
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  for (const auto& p : doc["points"]) EXPECT_TRUE(p.contains("metrics"));
}

TEST(RunOut, ASimulatedClockOverflowNamesTheFileAndTheKeysAndLeavesNoOut) {
  const TempDir dir;
  const std::string file = dir.write("e.json", "{}");
  const fs::path out = dir.path() / "result";
  const std::string line = expect_input_error(
      run_brickyard({"run", file, "--frames", "2", "--set", "costs.alpha=1e12", "--out", out.string()}));
  EXPECT_EQ(line.rfind(file + ": simulated time: a duration of ", 0), 0u) << line;
  EXPECT_NE(line.find("check the cost coefficients (costs.alpha, beta, gamma)"), std::string::npos) << line;
  EXPECT_FALSE(fs::exists(out));
}

TEST(RunOut, AMismatchShowsBothNumbersInFull) {
  const std::string line =
      expect_input_error(run_brickyard({"run", std::string(BRICKYARD_SOURCE_DIR) + "/experiments/table1-trace.json",
                                        "--frames", "2", "--set", "scene.fov_deg=30.0000001"}));
  EXPECT_NE(line.find(": expected 30 as in the trace "), std::string::npos) << line;
  EXPECT_NE(line.find(", got 30.0000001"), std::string::npos) << line;
}

const std::string kTinyRun =
    R"({"scene": {"volume": 256, "voxel_bytes": 1, "brick_size": 128, "image": [64, 64]},
        "cluster": {"devices": 2, "memory_mib": 1024}, "camera": {"frames": 3}, "costs": {"model": "gtx285"}})";

TEST(RunOut, ResultFilesNeverReplaceTheExperimentFileAndFollowLinks) {
  const TempDir dir;
  fs::create_directory(dir.path() / "r");
  const std::string file = dir.write("r/config.json", kTinyRun);
  const std::string line =
      expect_input_error(run_brickyard({"run", file, "--out", (dir.path() / "r").string(), "--force"}));
  EXPECT_NE(line.find("expected a file other than the input"), std::string::npos) << line;
  EXPECT_EQ(read_file(file), kTinyRun);
  // summary.json a link to a file elsewhere: the file is written, the link stays.
  const std::string e = dir.write("e.json", kTinyRun);
  fs::create_directory(dir.path() / "s");
  const std::string kept = dir.write("kept.json", "old");
  fs::create_symlink(kept, dir.path() / "s" / "summary.json");
  ASSERT_EQ(run_brickyard({"run", e, "--out", (dir.path() / "s").string(), "--force"}).exit_code, 0);
  EXPECT_TRUE(fs::is_symlink(dir.path() / "s" / "summary.json"));
  EXPECT_TRUE(nlohmann::json::parse(read_file(kept)).contains("points"));
}

TEST(RunOut, AReplacedResultKeepsItsModeAndAFailedRunRemovesEveryFolderItMade) {
  const TempDir dir;
  const std::string e = dir.write("e.json", kTinyRun);
  const fs::path out = dir.path() / "r";
  ASSERT_EQ(run_brickyard({"run", e, "--out", out.string()}).exit_code, 0);
  fs::permissions(out / "summary.json", fs::perms::owner_read | fs::perms::owner_write);
  ASSERT_EQ(run_brickyard({"run", e, "--out", out.string(), "--force"}).exit_code, 0);
  EXPECT_EQ(fs::status(out / "summary.json").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  const fs::path nested = dir.path() / "n1" / "n2" / "n3";
  expect_input_error(run_brickyard({"run", e, "--set", "costs.alpha=1e12", "--out", nested.string()}));
  EXPECT_FALSE(fs::exists(dir.path() / "n1"));
}

TEST(RunSweep, ALaterSetOfTheSameKeyWinsAndSweeps) {
  const TempDir dir;
  const std::string e = dir.write("e.json", kTinyRun);
  const CommandResult r = run_brickyard({"run", e, "--set", "camera.frames=3", "--set", "camera.frames=5,7", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto points = nlohmann::json::parse(r.out)["points"];
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0]["params"]["camera.frames"], 5);
  EXPECT_EQ(points[0]["metrics"]["frames"], 5);
  EXPECT_EQ(points[1]["metrics"]["frames"], 7);
}

TEST(RunSweep, TheEffectsListWritesEveryEffectParameter) {
  const TempDir dir;
  const std::string e = dir.write("e.json", R"({"effects": ["image_transfer", "compositing"],
                    "sweep": {"effects.compositing.ns_per_pixel_layer": [1, 100000]}})");
  const std::string line =
      expect_input_error(run_brickyard({"run", e, "--frames", "2", "--set", R"(effects=["compositing"])"}));
  EXPECT_EQ(line.rfind("--set effects: expected keys that do not write a swept key", 0), 0u) << line;
}

TEST(RunSweep, SectionsThatWriteDifferentKeysOfOneSectionMayBeSweptTogether) {
  const TempDir dir;
  const std::string e = dir.write("e.json", kTinyRun);
  const fs::path out = dir.path() / "r";
  const CommandResult r =
      run_brickyard({"run", e, "--frames", "2", "--set",
                     R"(cluster={"network":{"bandwidth_gbps":1}},{"network":{"bandwidth_gbps":100}})", "--set",
                     R"(cluster.network={"latency_us":5})", "--set", "cluster.reserve_mib=64", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto config = nlohmann::json::parse(read_file(out / "config.json"));
  ASSERT_EQ(config["points"].size(), 2u);
  for (const auto& p : config["points"]) {
    EXPECT_EQ(p["config"]["cluster"]["network"]["latency_us"], 5.0) << p;
    EXPECT_EQ(p["config"]["cluster"]["reserve_mib"], 64) << p;
  }
  EXPECT_EQ(config["points"][1]["config"]["cluster"]["network"]["bandwidth_gbps"], 100.0);
}

struct Overflow {
  std::string name;
  std::string experiment;
};

void PrintTo(const Overflow& c, std::ostream* os) { *os << c.name; }

class SimulatedClockOverflow : public ::testing::TestWithParam<Overflow> {};

// Every place a duration enters simulated time is checked: each of these used to wrap to a negative time.
TEST_P(SimulatedClockOverflow, IsOneLineNamingTheFile) {
  const TempDir dir;
  const std::string file = dir.write("e.json", GetParam().experiment);
  const std::string line = expect_input_error(run_brickyard({"run", file, "--frames", "2"}));
  EXPECT_EQ(line.rfind(file + ": simulated time: ", 0), 0u) << line;
  EXPECT_NE(line.find("does not fit the simulated clock"), std::string::npos) << line;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SimulatedClockOverflow,
    ::testing::Values(
        Overflow{"Latency", R"({"cluster": {"network": {"latency_us": 1e300}}, "effects": ["image_transfer"]})"},
        Overflow{"Bandwidth", R"({"cluster": {"network": {"bandwidth_gbps": 1e-200}}, "effects": ["image_transfer"]})"},
        Overflow{"Compositing",
                 R"({"effects": ["image_transfer", {"name": "compositing", "ns_per_pixel_layer": 1e300}]})"},
        Overflow{"SchedulerTime", R"({"effects": [{"name": "scheduler_time", "ns_per_job": 1e300}]})"},
        Overflow{"JobCost", R"({"costs": {"alpha": 1e12}})"}),
    [](const auto& p) { return p.param.name; });

TEST(JsonInput, ANulByteIsRefusedRatherThanEndingTheDocument) {
  const TempDir dir;
  const std::string file = dir.write("j.json", std::string("{\"devices\":2,\"jobs\":[]}\0junk{{", 30));
  const std::string line = expect_input_error(run_brickyard({"schedule", "--input", file, "--json"}));
  EXPECT_NE(line.find("expected valid JSON, got a NUL byte at byte 24"), std::string::npos) << line;
}

TEST(ScheduleUpload, AConstantThatOverflowsTheLoadsIsRefused) {
  const TempDir dir;
  const std::string file = dir.write("j.json", R"({"devices": 2, "jobs": [{"cost": 1e308, "holders": []}]})");
  const std::string line =
      expect_input_error(run_brickyard({"schedule", "--input", file, "--allow-upload", "1e308", "--json"}));
  EXPECT_EQ(line.rfind("--allow-upload: expected a C that keeps every load finite", 0), 0u) << line;
}

}  // namespace
}  // namespace brickyard::testing
