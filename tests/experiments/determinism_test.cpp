// One experiment, every way of running it: the same summary.json (wall times aside) and frames.csv, byte for byte,
// across repeated runs, 1, 2 and 3 threads, 1, 2 and 3 MPI ranks, costs from the model in memory or from the same
// costs in a trace file on disk, and a resume after a kill (by one process and by MPI ranks).
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "core/trace.hpp"
#include "experiments/config.hpp"
#include "experiments/resume_log.hpp"
#include "sim/model_trace.hpp"
#include "sim/simulator.hpp"

namespace brickyard {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using testing::CommandResult;
#ifdef BRICKYARD_MPIEXEC
using testing::mpirun;
#endif
using testing::read_file;
using testing::result_files_without_wall_times;
using testing::run_brickyard;
using testing::TempDir;

// 64 bricks of 16³ in 64³, 30 frames; random estimate noise, image transfer and compositing; 6 points of three
// device counts and two variants: a run takes some 10 ms.
constexpr const char* kExperiment = R"({
  "name": "determinism",
  "scene": {"volume": 64, "brick_size": 16, "image": [32, 32]},
  "cluster": {"memory_mib": 1, "reserve_mib": 0},
  "camera": {"frames": 30},
  "effects": [{"name": "estimate_noise", "relative_sigma": 0.2}, "image_transfer", "compositing"],
  "sweep": {"policy.variant": ["standard", "no-redundancy"], "cluster.devices": [2, 3, 5]}
})";
constexpr std::size_t kPoints = 6;

// The summary without each point's "costs" (where the costs came from, the model or a file: the one thing the two
// cost sources must report differently), then frames.csv.
std::string without_cost_source(const fs::path& dir) {
  const std::string files = result_files_without_wall_times(dir);
  const std::size_t csv = files.find("\n}\n") + 3;
  json summary = json::parse(files.substr(0, csv));
  for (auto& p : summary["points"]) p.erase("costs");
  return summary.dump(2) + "\n" + files.substr(csv);
}

TEST(Determinism, OneExperimentGivesByteIdenticalResultsHoweverItIsRun) {
  TempDir dir;
  const std::string file = dir.write("exp.json", kExperiment);
  const auto out = [&](const std::string& name) { return (dir.path() / name).string(); };
  const auto run = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args{"run", file, "--out", out(name)};
    args.insert(args.end(), extra.begin(), extra.end());
    const CommandResult r = run_brickyard(args);
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    return result_files_without_wall_times(out(name));
  };
  const std::string reference = run("threads1", {"--threads", "1"});
  ASSERT_NE(reference.find("\"frames\": 30"), std::string::npos) << reference;
  EXPECT_EQ(run("threads1-again", {"--threads", "1"}), reference) << "a second run";
  EXPECT_EQ(run("threads2", {"--threads", "2"}), reference) << "2 threads";
  EXPECT_EQ(run("threads3", {"--threads", "3"}), reference) << "3 threads";

  // A resume after a kill once the first point is logged, on 3 threads.
  {
    const CommandResult killed =
        run_brickyard({"run", file, "--out", out("killed"), "--threads", "1"}, {}, [&](int pid, const std::string&) {
          const std::string log = out("killed") + "/points.log";
          if (!fs::exists(log) || read_log_records(log).records.size() < 2) return true;
          kill(pid, SIGKILL);
          return false;
        });
    EXPECT_TRUE(killed.exit_code == 128 + SIGKILL || killed.exit_code == 0) << killed.err;
    const CommandResult r = run_brickyard({"run", file, "--resume", out("killed"), "--threads", "3"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(result_files_without_wall_times(out("killed")), reference) << "resumed";
  }

#ifdef BRICKYARD_MPIEXEC
  for (const int ranks : {1, 2, 3}) {
    const std::string name = "ranks" + std::to_string(ranks);
    ASSERT_EQ(mpirun(ranks, {"run", file, "--out", out(name), "--threads", "1"}, out(name + ".err")), 0)
        << read_file(out(name + ".err"));
    EXPECT_EQ(result_files_without_wall_times(out(name)), reference) << ranks << " ranks";
  }
  // A resume by 3 ranks of the 2-rank run, cut back to its first two points (rank 0's log keeps its first record,
  // rank 1's its first).
  {
    for (const std::string& log : {out("ranks2") + "/points.log", out("ranks2") + "/points.rank-1.log"}) {
      const LogRecords r = read_log_records(log);
      ASSERT_GE(r.records.size(), 2u);
      fs::resize_file(log, log_record_bytes(r.records[0]).size() + log_record_bytes(r.records[1]).size());
    }
    for (const char* f : {"summary.json", "frames.csv", "config.json"}) fs::remove(out("ranks2") + "/" + f);
    ASSERT_EQ(mpirun(3, {"run", file, "--resume", out("ranks2"), "--threads", "2"}, out("resume.err")), 0)
        << read_file(out("resume.err"));
    EXPECT_NE(read_file(out("resume.err")).find("2 of 6 points from its log, 4 to run"), std::string::npos)
        << read_file(out("resume.err"));
    EXPECT_EQ(result_files_without_wall_times(out("ranks2")), reference) << "resumed by 3 ranks";
  }
#else
  std::cout << "built without MPI: the rank counts are not compared\n";
#endif

  // The model's costs of this scene written to a trace file (float32 keeps each cost exactly) and replayed from disk.
  const Experiment e = load_experiment(file);
  const std::vector<Point> points = expand_points(e);
  ASSERT_EQ(points.size(), kPoints);
  write_trace(out("model.bytrace"), model_trace(model_trace_params(points[0].config)), CostEncoding::float32);
  json from_disk = json::parse(kExperiment);
  from_disk["costs"] = {{"source", "trace"}, {"trace", "model.bytrace"}};
  const std::string disk_file = dir.write("disk.json", from_disk.dump());
  const CommandResult r = run_brickyard({"run", disk_file, "--out", out("disk"), "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(without_cost_source(out("disk")), without_cost_source(out("threads1"))) << "costs from a trace on disk";
  // The same trace file with other bytes (float16 costs) changes the results: a resume of that run is refused.
  write_trace(out("model.bytrace"), model_trace(model_trace_params(points[0].config)), CostEncoding::float16);
  const std::string line = testing::expect_input_error(run_brickyard({"run", disk_file, "--resume", out("disk")}));
  EXPECT_NE(line.find("got a different costs.trace file (its bytes, or their CRC-32)"), std::string::npos) << line;
}

}  // namespace
}  // namespace brickyard
