// The command-line contract of distribute, schedule and camera-path, checked on the built binary: --json prints
// exactly one JSON document on stdout, bad input is one line on stderr with exit code 2 and nothing on stdout.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace brickyard {
namespace {

using nlohmann::json;
using testing::CommandResult;
using testing::expect_input_error;
using testing::parse_stdout;
using testing::run_brickyard;
using testing::TempDir;

TEST(Cli, HelpListsEverySubcommandOnStdout) {
  const CommandResult r = run_brickyard({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* name : {"run", "distribute", "schedule", "camera-path"}) {
    EXPECT_NE(r.out.find(std::string("  ") + name + " "), std::string::npos) << name;
  }
}

TEST(Cli, VersionPrintsTheProjectVersion) {
  const CommandResult r = run_brickyard({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, std::string("brickyard ") + BRICKYARD_VERSION + "\n");
}

TEST(Cli, NoSubcommandIsAUsageErrorOnStderr) {
  const CommandResult r = run_brickyard({});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("usage: brickyard"), std::string::npos);
}

TEST(Cli, AnUnknownSubcommandExitsTwoNamingTheValidOnes) {
  const std::string line = expect_input_error(run_brickyard({"simulate"}));
  EXPECT_NE(line.find("'simulate'"), std::string::npos) << line;
  for (const char* name : {"run", "distribute", "schedule", "camera-path"}) {
    EXPECT_NE(line.find(name), std::string::npos) << line;
  }
}

class SubcommandHelp : public ::testing::TestWithParam<const char*> {};

TEST_P(SubcommandHelp, PrintsItsOwnUsageAndExitsZero) {
  const CommandResult r = run_brickyard({GetParam(), "--help"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind(std::string("usage: brickyard ") + GetParam() + " ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("--help"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Cli, SubcommandHelp, ::testing::Values("run", "distribute", "schedule", "camera-path"));

TEST(Cli, AnUnknownOptionIsOneLineNamingIt) {
  const std::string line = expect_input_error(run_brickyard({"distribute", "--volum", "1024"}));
  EXPECT_NE(line.find("--volum"), std::string::npos) << line;
}

// ---- distribute

struct Grid {
  int gx, gy, gz;
};

// Eq. 1 computed here from the coordinates the command printed: sum over ordered pairs of sqrt(distance).
double eq1(const json& bricks, const json& held) {
  double q = 0;
  for (const auto& a : held) {
    for (const auto& b : held) {
      if (a == b) continue;
      const auto& p = bricks[a.get<std::size_t>()];
      const auto& r = bricks[b.get<std::size_t>()];
      double d2 = 0;
      for (int axis = 0; axis < 3; ++axis) d2 += std::pow(p[axis].get<double>() - r[axis].get<double>(), 2);
      q += std::sqrt(std::sqrt(d2));
    }
  }
  return q;
}

json distribute(std::vector<std::string> args) {
  args.insert(args.begin(), "distribute");
  args.push_back("--json");
  return parse_stdout<json>(run_brickyard(args));
}

TEST(Distribute, PrintsExactlyTheDocumentedKeys) {
  const json doc = distribute({"--volume", "1024", "--brick-size", "352", "--devices", "4", "--memory-mib", "1024"});
  std::set<std::string> keys;
  for (const auto& [k, v] : doc.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"grid", "bricks", "devices", "quality", "redundancy"}));
}

TEST(Distribute, BrickPositionIsItsIdInTheGrid) {
  const json doc =
      distribute({"--volume", "100,40,70", "--brick-size", "32", "--devices", "3", "--bricks-per-device", "30"});
  EXPECT_EQ(doc["grid"], json({4, 2, 3}));
  ASSERT_EQ(doc["bricks"].size(), 24u);
  for (int id = 0; id < 24; ++id) EXPECT_EQ(doc["bricks"][id], json({id % 4, (id / 4) % 2, id / 8})) << id;
}

TEST(Distribute, TheOneGibDeviceOfThePaperHoldsTenBricksAndRedundancyIsHeldOverBricks) {
  const json doc = distribute({"--volume", "1024", "--brick-size", "352", "--devices", "8", "--memory-mib", "1024"});
  ASSERT_EQ(doc["devices"].size(), 8u);
  std::size_t held = 0;
  std::vector<int> copies(27, 0);
  for (const auto& device : doc["devices"]) {
    EXPECT_LE(device.size(), 10u);
    held += device.size();
    std::set<int> distinct;
    for (const auto& b : device) {
      distinct.insert(b.get<int>());
      ++copies[b.get<std::size_t>()];
    }
    EXPECT_EQ(distinct.size(), device.size()) << "a device holds a brick twice";
  }
  EXPECT_NEAR(doc["redundancy"].get<double>(), static_cast<double>(held) / 27.0, 1e-12);
  for (int b = 0; b < 27; ++b) EXPECT_GE(copies[b], 1) << "brick " << b << " is on no device";
}

TEST(Distribute, QualityIsEquationOneOfEachDevicesBricks) {
  const json doc =
      distribute({"--volume", "512", "--brick-size", "128", "--devices", "5", "--bricks-per-device", "20"});
  ASSERT_EQ(doc["quality"].size(), 5u);
  for (std::size_t d = 0; d < 5; ++d) {
    const double expected = eq1(doc["bricks"], doc["devices"][d]);
    EXPECT_NEAR(doc["quality"][d].get<double>(), expected, 1e-9 * std::max(1.0, expected)) << d;
  }
}

TEST(Distribute, NoRedundancyPlacesEveryBrickExactlyOnce) {
  const json doc = distribute({"--volume", "1024", "--brick-size", "256", "--devices", "8", "--bricks-per-device", "16",
                               "--variant", "no-redundancy"});
  std::vector<int> copies(64, 0);
  for (const auto& device : doc["devices"]) {
    for (const auto& b : device) ++copies[b.get<std::size_t>()];
  }
  for (int b = 0; b < 64; ++b) EXPECT_EQ(copies[b], 1) << b;
  EXPECT_DOUBLE_EQ(doc["redundancy"].get<double>(), 1.0);
}

double total_quality(const json& doc) {
  double q = 0;
  for (const auto& v : doc["quality"]) q += v.get<double>();
  return q;
}

TEST(Distribute, OptimisingRaisesTheSpreadOfStandardAndLowersItForCluster) {
  const std::vector<std::string> base{
      "--volume", "1024", "--brick-size", "128", "--devices", "6", "--bricks-per-device", "200", "--seed", "3"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return total_quality(distribute(args));
  };
  EXPECT_GT(with({}), with({"--no-optimize"}));  // strictly: Listing 2 ran and found swaps
  EXPECT_LT(with({"--variant", "cluster"}), with({"--variant", "cluster", "--no-optimize"}));
}

TEST(Distribute, TheSameSeedPrintsTheSameDistribution) {
  const std::vector<std::string> args{"distribute", "--volume",  "1024", "--brick-size",
                                      "256",        "--devices", "7",    "--bricks-per-device",
                                      "20",         "--seed",    "11",   "--json"};
  const CommandResult a = run_brickyard(args), b = run_brickyard(args);
  EXPECT_EQ(a.exit_code, 0);
  EXPECT_EQ(a.out, b.out);
}

TEST(Distribute, WithoutJsonTheTableGoesToStderrAndStdoutStaysEmpty) {
  const CommandResult r = run_brickyard(
      {"distribute", "--volume", "1024", "--brick-size", "352", "--devices", "4", "--memory-mib", "1024"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("min distance"), std::string::npos);
  EXPECT_NE(r.err.find("redundancy"), std::string::npos);
}

TEST(Distribute, AMemoryTooSmallForOneBrickNamesTheOptionAndTheBrickSize) {
  // A 352³ brick with ghost voxels is 354³ · 2 bytes = 88723728 bytes; 200 MiB − 128 MiB reserve is less.
  const std::string line = expect_input_error(run_brickyard(
      {"distribute", "--volume", "1024", "--brick-size", "352", "--devices", "4", "--memory-mib", "200", "--json"}));
  EXPECT_EQ(line.rfind("--memory-mib: expected room for at least one brick of 88723728 bytes", 0), 0u) << line;
  EXPECT_NE(line.find("got 200 MiB"), std::string::npos) << line;
}

struct BadDistribute {
  std::vector<std::string> args;
  const char* names;  // what the error line must mention
};

class DistributeBadInput : public ::testing::TestWithParam<BadDistribute> {};

TEST_P(DistributeBadInput, IsOneLineNamingTheInput) {
  std::vector<std::string> args{"distribute"};
  args.insert(args.end(), GetParam().args.begin(), GetParam().args.end());
  args.push_back("--json");
  const std::string line = expect_input_error(run_brickyard(args));
  EXPECT_NE(line.find(GetParam().names), std::string::npos) << line;
}

INSTANTIATE_TEST_SUITE_P(
    Distribute, DistributeBadInput,
    ::testing::Values(
        BadDistribute{{"--volume", "1024,x", "--brick-size", "352", "--devices", "4", "--bricks-per-device", "10"},
                      "--volume"},
        BadDistribute{{"--volume", "1024", "--brick-size", "0", "--devices", "4", "--bricks-per-device", "10"},
                      "--brick-size"},
        BadDistribute{{"--volume", "1024", "--brick-size", "352", "--devices", "four", "--bricks-per-device", "10"},
                      "--devices"},
        BadDistribute{{"--volume", "1024", "--brick-size", "352", "--bricks-per-device", "10"}, "--devices"},
        BadDistribute{{"--volume", "1024", "--brick-size", "352", "--devices", "4"}, "--memory-mib"},
        BadDistribute{{"--volume", "1024", "--brick-size", "352", "--devices", "4", "--bricks-per-device", "10",
                       "--memory-mib", "1024"},
                      "--bricks-per-device"},
        BadDistribute{{"--volume", "1024", "--brick-size", "352", "--devices", "4", "--bricks-per-device", "10",
                       "--variant", "spread"},
                      "--variant"},
        BadDistribute{
            {"--volume", "1024", "--brick-size", "352", "--devices", "4", "--bricks-per-device", "10", "--seed", "-1"},
            "--seed"}));

// A value that is no number of the option's type says which type: integer options refuse fractions and integers
// beyond 64 bits (the option's own range, e.g. --seed >= 0, is checked after parsing).
TEST(CliBadInput, AValueOfTheWrongTypeNamesTheTypeTheOptionTakes) {
  const std::string integer = "expected an integer of at most 64 bits";
  for (const char* value : {"1.5", "9223372036854775808", "four"}) {
    const std::string line = expect_input_error(run_brickyard({"camera-path", "--frames", "2", "--seed", value}));
    EXPECT_NE(line.find("'--seed'"), std::string::npos) << line;
    EXPECT_NE(line.find(integer), std::string::npos) << line;
  }
  const std::string line = expect_input_error(run_brickyard({"camera-path", "--frames", "2", "--max-step", "fast"}));
  EXPECT_NE(line.find("'--max-step' is invalid: expected a number (see brickyard camera-path --help)"),
            std::string::npos)
      << line;
  EXPECT_EQ(line.find("integer"), std::string::npos) << line;
}

// ---- schedule

struct Schedule {
  std::vector<int> assignment;
  std::vector<double> loads;
  double makespan;
  double lower_bound;
};

Schedule schedule(const TempDir& dir, const std::string& jobs, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"schedule", "--input", dir.write("jobs.json", jobs), "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  const json doc = parse_stdout<json>(run_brickyard(args));
  std::set<std::string> keys;
  for (const auto& [k, v] : doc.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"assignment", "loads", "makespan", "lower_bound"}));
  return {doc["assignment"].get<std::vector<int>>(), doc["loads"].get<std::vector<double>>(),
          doc["makespan"].get<double>(), doc["lower_bound"].get<double>()};
}

TEST(Schedule, GreedyPlacesLongestFirstOnTheLeastLoadedHolder) {
  // By hand: 3 → device 0 (tie 3 vs 3 goes to the lower id), 2 → device 1 (5 vs 2), 2 → device 1 (5 vs 4).
  TempDir dir;
  const Schedule s = schedule(dir, R"({"devices":2,"jobs":[{"cost":3,"holders":[0,1]},{"cost":2,"holders":[0,1]},
                                       {"cost":2,"holders":[0,1]}]})");
  EXPECT_EQ(s.assignment, (std::vector<int>{0, 1, 1}));
  EXPECT_EQ(s.loads, (std::vector<double>{3, 4}));
  EXPECT_EQ(s.makespan, 4);
  EXPECT_DOUBLE_EQ(s.lower_bound, 3.5);  // the work, 7, over 2 devices
}

TEST(Schedule, ExactBeatsGreedyWhereLongestFirstIsNotOptimal) {
  // Greedy: 3|3, then 2 → 0, 2 → 1, 2 → 0: loads 7 and 5. The optimum puts 3+3 on one device, 2+2+2 on the other: 6.
  TempDir dir;
  const std::string jobs = R"({"devices":2,"jobs":[{"cost":3,"holders":[0,1]},{"cost":3,"holders":[0,1]},
      {"cost":2,"holders":[0,1]},{"cost":2,"holders":[0,1]},{"cost":2,"holders":[0,1]}]})";
  const Schedule greedy = schedule(dir, jobs);
  const Schedule improved = schedule(dir, jobs, {"--scheduler", "improved"});
  const Schedule exact = schedule(dir, jobs, {"--scheduler", "exact"});
  EXPECT_EQ(greedy.makespan, 7);
  EXPECT_EQ(exact.makespan, 6);
  EXPECT_LE(improved.makespan, greedy.makespan);
  EXPECT_GE(improved.makespan, exact.makespan);
  EXPECT_GE(exact.makespan, exact.lower_bound);
  EXPECT_DOUBLE_EQ(exact.lower_bound, 6);
}

TEST(Schedule, AJobOnlyOneDeviceHoldsGoesThereAndSpeedsDivideCosts) {
  // Job 0 (cost 4) only on device 0 (speed 1): load 4. Job 1 (cost 4) on either: device 1 (speed 2) finishes at 2.
  TempDir dir;
  const Schedule s = schedule(dir, R"({"devices":2,"speeds":[1,2],"jobs":[{"cost":4,"holders":[0]},
                                       {"cost":4,"holders":[0,1]}]})");
  EXPECT_EQ(s.assignment, (std::vector<int>{0, 1}));
  EXPECT_EQ(s.loads, (std::vector<double>{4, 2}));
  EXPECT_EQ(s.makespan, 4);
}

TEST(Schedule, EveryJobGoesToAHolderAndLoadsAddUp) {
  TempDir dir;
  std::string jobs = R"({"devices":3,"speeds":[1,1.5,0.5],"jobs":[)";
  const std::vector<std::vector<int>> holders{{0}, {1, 2}, {0, 2}, {0, 1, 2}, {2}, {1}, {0, 1}, {1, 2}};
  for (std::size_t j = 0; j < holders.size(); ++j) {
    if (j) jobs += ',';  // appended piece by piece: GCC 12 misreads "," + s as overlapping (-Wrestrict)
    jobs.append(R"({"cost":)").append(std::to_string(1.25 * static_cast<double>(j + 1)));
    jobs.append(R"(,"holders":)").append(json(holders[j]).dump()).append("}");
  }
  jobs += "]}";
  for (const char* kind : {"greedy", "improved", "exact"}) {
    const Schedule s = schedule(dir, jobs, {"--scheduler", kind});
    const std::vector<double> speed{1, 1.5, 0.5};
    std::vector<double> loads(3, 0);
    for (std::size_t j = 0; j < holders.size(); ++j) {
      const int d = s.assignment[j];
      EXPECT_NE(std::find(holders[j].begin(), holders[j].end(), d), holders[j].end()) << kind << " job " << j;
      loads[static_cast<std::size_t>(d)] += 1.25 * static_cast<double>(j + 1) / speed[static_cast<std::size_t>(d)];
    }
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(s.loads[d], loads[d], 1e-12) << kind;
    EXPECT_DOUBLE_EQ(s.makespan, *std::max_element(s.loads.begin(), s.loads.end())) << kind;
    EXPECT_GE(s.makespan, s.lower_bound) << kind;
  }
}

TEST(Schedule, AllowUploadLetsAJobNoDeviceHoldsRunAnywhereForItsCostPlusC) {
  TempDir dir;
  const Schedule s = schedule(dir, R"({"devices":2,"jobs":[{"cost":1,"holders":[]},{"cost":3,"holders":[0]}]})",
                              {"--allow-upload", "5"});
  // The upload job costs 1 + 5 = 6 wherever it goes; device 1 is empty, so it goes there.
  EXPECT_EQ(s.assignment, (std::vector<int>{1, 0}));
  EXPECT_EQ(s.loads, (std::vector<double>{3, 6}));
}

struct BadJobs {
  const char* jobs;
  const char* line;  // the expected error line after "FILE: "
};

class ScheduleBadInput : public ::testing::TestWithParam<BadJobs> {};

TEST_P(ScheduleBadInput, IsOneLineWithTheFileThePointerAndWhatWasExpected) {
  TempDir dir;
  const std::string file = dir.write("JOBS.json", GetParam().jobs);
  const std::string line = expect_input_error(run_brickyard({"schedule", "--input", file, "--json"}));
  EXPECT_EQ(line, file + ": " + GetParam().line);
}

INSTANTIATE_TEST_SUITE_P(
    Schedule, ScheduleBadInput,
    ::testing::Values(
        BadJobs{R"({"devices":2,"jobs":[{"cost":1,"holders":[0]},{"cost":2,"holders":[1]},{"cost":3,"holders":[0]},
                  {"cost":-1,"holders":[1]}]})",
                "/jobs/3/cost: expected a number >= 0, got -1"},
        BadJobs{R"({"devices":2,"jobs":[{"cost":"3","holders":[0]}]})",
                "/jobs/0/cost: expected a number >= 0, got \"3\""},
        BadJobs{R"({"devices":2,"jobs":[{"cost":1,"holders":[]}]})",
                "/jobs/0/holders: expected at least one device holding the job (or --allow-upload C), got []"},
        BadJobs{R"({"devices":2,"jobs":[{"cost":1,"holders":[2]}]})",
                "/jobs/0/holders/0: expected an integer in [0, 1], got 2"},
        BadJobs{R"({"devices":2,"jobs":[{"cost":1,"holders":[1,1]}]})",
                "/jobs/0/holders: expected distinct device ids, got [1,1]"},
        BadJobs{R"({"devices":2,"jobs":[{"cost":1,"holders":[0],"brick":4}]})",
                "/jobs/0/brick: expected one of cost, holders, got the unknown key \"brick\""},
        BadJobs{R"({"devices":2,"jobs":[],"speed":[1,1]})",
                "/speed: expected one of devices, jobs, speeds (did you mean speeds?), got the unknown key \"speed\""},
        BadJobs{R"({"devices":2,"jobs":[],"speeds":[1]})", "/speeds: expected 2 speeds (one per device), got 1"},
        BadJobs{R"({"devices":2,"jobs":[],"speeds":[1,0]})", "/speeds/1: expected a number > 0, got 0"},
        BadJobs{R"({"devices":0,"jobs":[]})", "/devices: expected an integer in [1, 1048576], got 0"},
        BadJobs{R"({"jobs":[]})", "expected an object with \"devices\" and \"jobs\", got no \"devices\""},
        BadJobs{R"([1,2])", "expected an object, got [1,2]"},
        // Review regressions: nlohmann keeps the last of two equal keys silently, throws out_of_range (an
        // "internal error") on 1e400, recurses past the stack on deep nesting; sums of huge costs printed null.
        BadJobs{R"({"devices":2,"devices":3,"jobs":[]})", "/devices: expected every key once, got \"devices\" twice"},
        BadJobs{R"({"devices":2,"jobs":[{"cost":1,"holders":[0]},{"cost":1,"cost":2,"holders":[0]}]})",
                "/jobs/1/cost: expected every key once, got \"cost\" twice"},
        BadJobs{R"({"devices":2,"jobs":[{"cost":1e400,"holders":[0]}]})",
                "expected valid JSON, got number overflow parsing '1e400'"},
        BadJobs{R"({"devices":2,"jobs":[{"cost":1e308,"holders":[0]},{"cost":1e308,"holders":[1]}]})",
                "/jobs: expected costs whose sum divided by the smallest speed is a finite number, got a sum that "
                "overflows a double"}));

TEST(Schedule, NestingDeeperThanTheLimitIsOneLineNotAStackOverflow) {
  TempDir dir;
  const std::string file = dir.write("JOBS.json", std::string(100000, '[') + std::string(100000, ']'));
  const std::string line = expect_input_error(run_brickyard({"schedule", "--input", file, "--json"}));
  EXPECT_NE(line.find("expected JSON nested at most 64 deep"), std::string::npos) << line;
}

TEST(Schedule, ADirectoryAsInputIsNamedAsOne) {
  TempDir dir;
  const std::string line = expect_input_error(run_brickyard({"schedule", "--input", dir.path().string(), "--json"}));
  EXPECT_EQ(line, dir.path().string() + ": expected a JSON file, got a directory");
}

class StrayArgument : public ::testing::TestWithParam<std::vector<std::string>> {};

// Boost.Program_options drops a word that no option takes unless the parser is told there are no positionals.
TEST_P(StrayArgument, IsRefusedInsteadOfIgnored) {
  TempDir dir;
  std::vector<std::string> args = GetParam();
  for (auto& a : args) {
    if (a == "JOBS") a = dir.write("JOBS.json", R"({"devices":1,"jobs":[]})");
  }
  args.emplace_back("stray");
  const std::string line = expect_input_error(run_brickyard(args));
  EXPECT_NE(line.find("too many positional options"), std::string::npos) << line;
}

INSTANTIATE_TEST_SUITE_P(Cli, StrayArgument,
                         ::testing::Values(std::vector<std::string>{"distribute", "--volume", "8", "--brick-size", "4",
                                                                    "--devices", "2", "--bricks-per-device", "8",
                                                                    "--json"},
                                           std::vector<std::string>{"schedule", "--input", "JOBS", "--json"},
                                           std::vector<std::string>{"camera-path", "--frames", "2", "--json"}));

TEST(Schedule, MalformedJsonNamesTheFileAndTheSyntaxError) {
  TempDir dir;
  const std::string file = dir.write("JOBS.json", R"({"devices":2,"jobs":[{"cost":1,}]})");
  const std::string line = expect_input_error(run_brickyard({"schedule", "--input", file, "--json"}));
  EXPECT_EQ(line.rfind(file + ": expected valid JSON, got a parse error at line 1", 0), 0u) << line;
}

TEST(Schedule, AMissingInputFileIsOneLineNamingIt) {
  const std::string line = expect_input_error(run_brickyard({"schedule", "--input", "/nonexistent/jobs.json"}));
  EXPECT_EQ(line.rfind("/nonexistent/jobs.json: cannot open", 0), 0u) << line;
}

TEST(Schedule, AnUnknownSchedulerNamesTheOption) {
  TempDir dir;
  const std::string file = dir.write("JOBS.json", R"({"devices":1,"jobs":[]})");
  const std::string line = expect_input_error(run_brickyard({"schedule", "--input", file, "--scheduler", "lpt"}));
  EXPECT_EQ(line.rfind("--scheduler: ", 0), 0u) << line;
}

// ---- camera-path

TEST(CameraPath, EyeStaysOutsideFocusInsideAndStepsAreBounded) {
  const json doc =
      parse_stdout<json>(run_brickyard({"camera-path", "--frames", "300", "--seed", "7", "--volume", "200,100,50",
                                        "--max-step", "0.02", "--max-distance", "1.5", "--json"}));
  const auto& frames = doc["frames"];
  ASSERT_EQ(frames.size(), 300u);
  const double size[3] = {200, 100, 50};
  const double diagonal = std::sqrt(200.0 * 200 + 100 * 100 + 50 * 50);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto eye = frames[f]["eye"].get<std::vector<double>>();
    const auto focus = frames[f]["focus"].get<std::vector<double>>();
    bool eye_inside = true;
    double to_centre = 0;
    for (int a = 0; a < 3; ++a) {
      eye_inside = eye_inside && eye[a] > 0 && eye[a] < size[a];
      EXPECT_GE(focus[a], 0) << f;
      EXPECT_LE(focus[a], size[a]) << f;
      to_centre += std::pow(eye[a] - size[a] / 2, 2);
    }
    EXPECT_FALSE(eye_inside) << "frame " << f;
    EXPECT_LE(std::sqrt(to_centre), 1.5 * diagonal * (1 + 1e-12)) << f;
    if (f == 0) continue;
    for (const char* key : {"eye", "focus"}) {
      const auto now = frames[f][key].get<std::vector<double>>();
      const auto before = frames[f - 1][key].get<std::vector<double>>();
      const double step = std::sqrt(std::pow(now[0] - before[0], 2) + std::pow(now[1] - before[1], 2) +
                                    std::pow(now[2] - before[2], 2));
      EXPECT_LE(step, 0.02 * diagonal * (1 + 1e-12)) << key << " frame " << f;
    }
  }
}

TEST(CameraPath, TheSameSeedGivesTheSamePathAndAnotherSeedAnother) {
  auto path = [](const char* seed) {
    return run_brickyard({"camera-path", "--frames", "50", "--seed", seed, "--json"}).out;
  };
  EXPECT_EQ(path("5"), path("5"));
  EXPECT_NE(path("5"), path("6"));
}

TEST(CameraPath, HelpShowsDefaultsAsWritten) {
  const CommandResult r = run_brickyard({"camera-path", "--help"});
  EXPECT_NE(r.out.find("(=0.03)"), std::string::npos) << r.out;
}

TEST(CameraPath, AHugeStepIsNamedInAShortNumber) {
  const std::string line =
      expect_input_error(run_brickyard({"camera-path", "--frames", "3", "--max-step", "1e308", "--json"}));
  EXPECT_NE(line.find("max_step 1e+308"), std::string::npos) << line;
  EXPECT_LT(line.size(), 300U) << line;
}

TEST(CameraPath, ZeroFramesIsABadValue) {
  const std::string line = expect_input_error(run_brickyard({"camera-path", "--frames", "0", "--json"}));
  EXPECT_EQ(line, "--frames: expected an integer in [1, 100000000], got 0");
}

}  // namespace
}  // namespace brickyard
