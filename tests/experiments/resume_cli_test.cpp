// brickyard run --resume on the built binary: a run killed with SIGKILL at several moments, a log torn by hand at
// every part of its last record, a full disk, and experiments that differ from the log's; the resumed result files
// must be those of an uninterrupted run, byte for byte (the wall times aside).
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "experiments/commands.hpp"
#include "experiments/point_record.hpp"
#include "experiments/resume_log.hpp"

namespace brickyard {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using testing::CommandResult;
using testing::expect_input_error;
using testing::read_file;
using testing::result_files_without_wall_times;
using testing::run_brickyard;
using testing::TempDir;

// 512 bricks of 16³ in 128³, 200 frames, estimate noise drawn from the seed: about 0.3 s per point here, so that a kill
// after two points leaves four to run.
constexpr const char* kExperiment = R"({
  "name": "resume",
  "scene": {"volume": 128, "brick_size": 16, "image": [48, 48]},
  "cluster": {"memory_mib": 4, "reserve_mib": 0},
  "camera": {"frames": 200},
  "effects": [{"name": "estimate_noise", "relative_sigma": 0.1}],
  "sweep": {"cluster.devices": [2, 3, 4, 5, 6, 7]}
})";
constexpr int kPoints = 6;

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class Resume : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = dir_.write("exp.json", kExperiment);
    const CommandResult r = run({"--out", ref().string(), "--threads", "1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    reference_ = result_files_without_wall_times(ref());
  }
  fs::path ref() const { return dir_.path() / "ref"; }
  fs::path out(const std::string& name) const { return dir_.path() / name; }
  CommandResult run(std::vector<std::string> extra,
                    const std::function<bool(int, const std::string&)>& while_running = {}) const {
    std::vector<std::string> args{"run", file_};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_brickyard(args, {}, while_running);
  }
  // Resumes DIR and expects the uninterrupted run's files, having taken `logged` points from the log.
  void expect_resumed(const fs::path& d, int logged) const {
    const CommandResult r = run({"--resume", d.string(), "--threads", "3"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("resuming " + d.string() + ": " + std::to_string(logged) + " of 6 points from its log, " +
                         std::to_string(kPoints - logged) + " to run"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(count_of(r.err, " done ("), kPoints - logged) << r.err;  // only the missing points ran
    EXPECT_EQ(result_files_without_wall_times(d), reference_);
  }
  TempDir dir_;
  std::string file_;
  std::string reference_;
};

TEST_F(Resume, AfterSigkillAtAnyMomentFinishesOnlyTheMissingPointsWithTheUninterruptedResults) {
  struct Moment {
    const char* name;
    std::function<bool(const fs::path&, const std::string&)> now;  // kill now?
  };
  const std::vector<Moment> moments{
      {"at once", [](const fs::path&, const std::string&) { return true; }},
      {"once the log exists", [](const fs::path& d, const std::string&) { return fs::exists(d / "points.log"); }},
      {"after two points", [](const fs::path&, const std::string& err) { return count_of(err, " done (") >= 2; }},
  };
  int n = 0;
  for (const Moment& m : moments) {
    SCOPED_TRACE(m.name);
    const fs::path d = out("killed" + std::to_string(n++));
    const CommandResult killed = run({"--out", d.string(), "--threads", "2"}, [&](int pid, const std::string& err) {
      if (!m.now(d, err)) return true;
      kill(pid, SIGKILL);
      return false;
    });
    ASSERT_EQ(killed.exit_code, 128 + SIGKILL) << killed.err;  // killed before it finished
    EXPECT_FALSE(fs::exists(d / "summary.json"));
    const int logged = count_of(killed.err, " done (");  // at least these are in the log
    const CommandResult r = run({"--resume", d.string(), "--threads", "3"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const int ran = count_of(r.err, " done (");
    EXPECT_LE(ran, kPoints - logged) << r.err;
    EXPECT_NE(r.err.find("resuming " + d.string() + ": " + std::to_string(kPoints - ran) + " of 6 points"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(result_files_without_wall_times(d), reference_);
  }
}

// Every point logged, the result files not yet written (a kill between the last point and them): nothing runs.
TEST_F(Resume, AfterEveryPointWasLoggedRunsNothingAndWritesTheResults) {
  const fs::path d = out("all");
  fs::copy(ref(), d);
  for (const char* f : {"summary.json", "frames.csv", "config.json"}) fs::remove(d / f);
  const CommandResult r = run({"--resume", d.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("6 of 6 points from its log, 0 to run"), std::string::npos) << r.err;
  EXPECT_EQ(count_of(r.err, " done ("), 0) << r.err;
  EXPECT_EQ(result_files_without_wall_times(d), reference_);
}

// The log's records, as read_log_records finds them, and where each begins.
std::vector<std::uint64_t> record_starts(const fs::path& log) {
  std::vector<std::uint64_t> starts;
  std::uint64_t at = 0;
  for (const Json& r : read_log_records(log.string()).records) {
    starts.push_back(at);
    at += log_record_bytes(r).size();
  }
  starts.push_back(at);
  return starts;
}

// A kill in the middle of a write leaves a prefix of the last record: at every byte offset of it the record is not
// trusted (and the ones before it are), and a last record whose checksum fails is cut there too. A log of three
// small records written here (a point of two frames each), so that every offset takes no time.
TEST(ResumeLog, ATornOrCorruptLastRecordIsNeverTrustedAtAnyByteOffset) {
  RunResult r;
  r.metrics.mean_max_render_ms = 1.25;
  r.frames.resize(2);
  r.frames[1].device_render_ms = {0.5, 0.75};
  r.effects = {"render"};
  const std::string header = log_record_bytes(json{{"format", "brickyard resume log"}});
  const std::string first = log_record_bytes(point_record_json(0, r));
  r.metrics.mean_max_render_ms = 2.5;
  const std::string last = log_record_bytes(point_record_json(1, r));
  const std::string bytes = header + first + last;
  TempDir dir;
  const fs::path torn = dir.path() / "points.log";
  for (std::size_t cut = header.size() + first.size(); cut < bytes.size(); ++cut) {
    std::ofstream(torn, std::ios::binary | std::ios::trunc) << bytes.substr(0, cut);
    const LogRecords log = read_log_records(torn.string());
    ASSERT_EQ(log.records.size(), 2u) << "cut at " << cut;
    ASSERT_EQ(log.trusted_bytes, header.size() + first.size()) << "cut at " << cut;
    ASSERT_EQ(log.file_bytes, cut);
  }
  for (std::size_t flip = header.size() + first.size(); flip < bytes.size(); ++flip) {
    std::string changed = bytes;
    changed[flip] = static_cast<char>(changed[flip] ^ 0x10);
    std::ofstream(torn, std::ios::binary | std::ios::trunc) << changed;
    ASSERT_EQ(read_log_records(torn.string()).records.size(), 2u) << "flip at " << flip;
  }
  std::ofstream(torn, std::ios::binary | std::ios::trunc) << bytes;
  const LogRecords whole = read_log_records(torn.string());
  ASSERT_EQ(whole.records.size(), 3u);
  PointResult p;
  EXPECT_EQ(point_record_from(whole.records[2], p), 1u);
  EXPECT_EQ(p.result.metrics.mean_max_render_ms, 2.5);
  ASSERT_EQ(p.per_seed.size(), 1u);  // a point's frames stay with its camera seed's run
  ASSERT_EQ(p.per_seed[0].frames.size(), 2u);
  EXPECT_EQ(p.per_seed[0].frames[1].device_render_ms, (std::vector<double>{0.5, 0.75}));
}

// A point's per-job errors against costs.reference (the fidelity comparison's) survive the record, as every other
// metric does: a resumed run and a point computed on another MPI rank report them.
TEST(ResumeLog, APointsPerJobErrorsSurviveItsRecord) {
  RunResult r;
  r.metrics.job_errors = 1234;
  r.metrics.job_error_median = 0.0375;
  r.metrics.job_error_p95 = 0.125;
  PointResult p;
  EXPECT_EQ(point_record_from(point_record_json(3, r), p), 3u);
  ASSERT_EQ(p.per_seed.size(), 1u);
  for (const RunMetrics* m : {&p.per_seed[0].metrics, &p.result.metrics}) {
    EXPECT_EQ(m->job_errors, 1234);
    EXPECT_EQ(m->job_error_median, 0.0375);
    EXPECT_EQ(m->job_error_p95, 0.125);
  }
}

// The same, end to end: a log cut inside each part of its last record (the record's head, its payload) or with a
// flipped payload byte is resumed with that point computed again, and the results are the uninterrupted ones.
TEST_F(Resume, ALogCutInsideItsLastRecordIsResumedWithThatPointComputedAgain) {
  const fs::path log = ref() / "points.log";
  const std::vector<std::uint64_t> starts = record_starts(log);
  const std::uint64_t last = starts[kPoints];
  const std::string bytes = read_file(log);
  int n = 0;
  for (const std::uint64_t cut :
       {last + 1, last + 4, last + 11, last + 12, (last + starts.back()) / 2, starts.back() - 1, starts.back() + 0}) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const fs::path d = out("cut" + std::to_string(n++));
    fs::create_directory(d);
    std::string kept = bytes.substr(0, cut);
    if (cut == starts.back()) kept[kept.size() - 3] = static_cast<char>(kept[kept.size() - 3] ^ 1);  // whole, corrupt
    std::ofstream(d / "points.log", std::ios::binary) << kept;
    expect_resumed(d, kPoints - 1);
    EXPECT_EQ(read_file(d / "points.log").size(), bytes.size());  // the torn tail replaced by the whole record
  }
}

// A full disk (here a file size limit, which the kernel enforces for root too): one line, exit 2, no torn record, and
// the run resumes from the points that were logged.
TEST_F(Resume, AFullDiskIsOneLineAndLeavesALogThatResumes) {
  const std::vector<std::uint64_t> starts = record_starts(ref() / "points.log");
  const fs::path d = out("full");
  const fs::path err = out("full.err");
  const rlim_t limit = starts[2] + (starts[3] - starts[2]) / 2;  // the header, one point and half of the next
  const std::string bin = testing::brickyard_binary();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const rlimit lim{limit, limit};
    setrlimit(RLIMIT_FSIZE, &lim);
    signal(SIGXFSZ, SIG_IGN);
    if (freopen(err.c_str(), "w", stderr) == nullptr || freopen("/dev/null", "w", stdout) == nullptr) _exit(99);
    execl(bin.c_str(), bin.c_str(), "run", file_.c_str(), "--out", d.c_str(), "--threads", "1", nullptr);
    _exit(98);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  CommandResult r;
  r.exit_code = WEXITSTATUS(status);
  r.err = read_file(err);
  // Exit 2, nothing on stdout, the error the last line on stderr (after point 0's progress line).
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::vector<std::string> lines = testing::lines_of(r.err);
  ASSERT_FALSE(lines.empty());
  const std::string& line = lines.back();
  EXPECT_EQ(lines.size(), 2u) << r.err;
  EXPECT_NE(
      line.find("--out " + d.string() + ": cannot append to " + (d / "points.log").string() + " (File too large)"),
      std::string::npos)
      << line;
  EXPECT_NE(line.find("--resume " + d.string()), std::string::npos) << line;
  const LogRecords log = read_log_records((d / "points.log").string());
  EXPECT_EQ(log.trusted_bytes, log.file_bytes);  // the record that did not fit was taken back
  EXPECT_EQ(log.records.size(), 2u);             // the header and point 0
  EXPECT_FALSE(fs::exists(d / "summary.json"));
  expect_resumed(d, 1);
}

TEST_F(Resume, AnExperimentThatChangesAnyResultIsRefusedNamingTheKey) {
  const fs::path d = out("changed");
  fs::copy(ref(), d);
  fs::remove(d / "summary.json");
  const std::string log_before = read_file(d / "points.log");
  struct Change {
    std::vector<std::string> args;
    std::string names;
  };
  json changed_file = json::parse(kExperiment);
  changed_file["effects"][0]["relative_sigma"] = 0.2;
  const std::string other = dir_.write("other.json", changed_file.dump());
  const std::vector<Change> changes{
      {{"run", file_, "--set", "cluster.memory_mib=5"},
       "a different cluster.memory_mib (point 0: 4 in the log, 5 now)"},
      {{"run", file_, "--frames", "201"}, "a different camera.frames (point 0: 200 in the log, 201 now)"},
      {{"run", file_, "--set", "cluster.devices=2,3,4,5,6,8"},
       "a different cluster.devices (point 5: 7 in the log, 8 now)"},
      {{"run", file_, "--set", "cluster.devices=2,3"}, "a different sweep (6 points in the log, 2 now)"},
      {{"run", file_, "--set", "seed=2"}, "a different seed (point 0: 1 in the log, 2 now)"},
      {{"run", other}, "a different effects"},
  };
  for (const Change& c : changes) {
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"--resume", d.string()});
    const std::string line = expect_input_error(run_brickyard(args));
    EXPECT_NE(
        line.find("--resume " + d.string() + ": expected the experiment that the log was written for, got " + c.names),
        std::string::npos)
        << line;
  }
  EXPECT_EQ(read_file(d / "points.log"), log_before);
  EXPECT_FALSE(fs::exists(d / "summary.json"));
}

TEST_F(Resume, ADirectoryThatTakesNoFilesOrBadOptionsAreRefusedBeforeAnyPointRuns) {
  const std::string proc = "/proc/brickyard-resume-test";
  EXPECT_NE(expect_input_error(run({"--out", proc})).find("--out " + proc), std::string::npos);
  EXPECT_NE(expect_input_error(run({"--resume", proc})).find("no file can be made in /proc"), std::string::npos);
  EXPECT_NE(expect_input_error(run({"--resume", ref().string(), "--force"})).find("expected no --force"),
            std::string::npos);
  EXPECT_NE(expect_input_error(run({"--resume", ref().string(), "--out", out("x").string()}))
                .find("expected no --out, or the same directory"),
            std::string::npos);
  // A fresh run does not take over a directory where an earlier run left its log.
  const fs::path d = out("logged");
  fs::create_directory(d);
  fs::copy(ref() / "points.log", d / "points.log");
  EXPECT_NE(expect_input_error(run({"--out", d.string()})).find("points.log, an earlier run's log (pass --resume"),
            std::string::npos);
  // Result files without a log are no run to finish.
  const fs::path old = out("old");
  fs::create_directory(old);
  fs::copy(ref() / "summary.json", old / "summary.json");
  EXPECT_NE(expect_input_error(run({"--resume", old.string()})).find("with summary.json but no log"),
            std::string::npos);
  if (geteuid() != 0) {  // root writes anywhere: the permission bits say nothing to it
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_NE(expect_input_error(run({"--resume", d.string()})).find("no file can be made"), std::string::npos);
    fs::permissions(d, fs::perms::owner_all);
  }
}

// --force starts over: the earlier logs go, and the new run's log holds only its own points.
TEST_F(Resume, ForceStartsOverWithoutTheEarlierLogs) {
  const fs::path d = out("again");
  fs::copy(ref(), d);
  std::ofstream(d / "points.rank-2.log") << "left by an earlier MPI run";
  const CommandResult r = run({"--out", d.string(), "--force", "--set", "cluster.memory_mib=5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(d / "points.rank-2.log"));
  EXPECT_EQ(read_log_records((d / "points.log").string()).records.size(), kPoints + 1u);
  const std::string line = expect_input_error(run({"--resume", d.string()}));
  EXPECT_NE(line.find("cluster.memory_mib (point 0: 5 in the log, 4 now)"), std::string::npos) << line;
}

}  // namespace
}  // namespace brickyard
