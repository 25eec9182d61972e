// brickyard trace-encode on the built binary: a trace captured with the CPU reference raycaster (float32) rewritten
// as log8 and back, the loss it reports recomputed here from the two files, and the bad input it refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "core/trace.hpp"

namespace brickyard {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::expect_input_error;
using testing::read_file;
using testing::run_brickyard;
using testing::TempDir;
using Args = std::vector<std::string>;

// 8 bricks of 32³ in 64³, a 32² image, 4 frames, exact (float32) host-clock costs.
std::string capture(const TempDir& dir) {
  const std::string t = (dir.path() / "t.bytrace").string();
  const CommandResult r =
      run_brickyard({"trace", "--backend", "cpu", "--volume", "64", "--brick-size", "32", "--image", "32", "--min-edge",
                     "2", "--frames", "4", "--warmup", "0", "--encoding", "float32", "--out", t});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return t;
}

TEST(TraceEncode, WritesLog8AndReportsTheLossMeasuredBetweenTheTwoFiles) {
  const TempDir dir;
  const std::string in = capture(dir);
  const std::string out = (dir.path() / "t8.bytrace").string();
  const CommandResult r = run_brickyard({"trace-encode", in, "--encoding", "log8", "--out", out, "--json"});
  const auto j = testing::parse_stdout<nlohmann::json>(r);
  const Trace a = read_trace(in), b = read_trace(out);
  EXPECT_EQ(read_trace_summary(out).encoding, CostEncoding::log8);
  EXPECT_EQ(b.boxes, a.boxes);
  EXPECT_EQ(b.poses, a.poses);
  EXPECT_EQ(b.header.command, a.header.command);  // the capture's provenance stays
  EXPECT_EQ(b.header.gpu, a.header.gpu);
  EXPECT_EQ(
      b.header.encoded_from.rfind("float32 trace " + in + " (" + std::to_string(fs::file_size(in)) + " bytes), ", 0),
      0u)
      << b.header.encoded_from;
  EXPECT_NE(b.header.encoded_from.find("brickyard trace-encode " + in + " --encoding log8"), std::string::npos);
  // The loss, recomputed from the two files: max and median of |b/a - 1| over the positive costs.
  std::vector<double> e;
  float lo = 1e30f, hi = 0;
  for (std::size_t i = 0; i < a.cost_ms.size(); ++i) {
    ASSERT_GT(a.cost_ms[i], 0.0f);  // measured times
    e.push_back(std::abs(static_cast<double>(b.cost_ms[i]) / a.cost_ms[i] - 1));
    lo = std::min(lo, a.cost_ms[i]), hi = std::max(hi, a.cost_ms[i]);
  }
  std::sort(e.begin(), e.end());
  const double median = e.size() % 2 == 1 ? e[e.size() / 2] : (e[e.size() / 2 - 1] + e[e.size() / 2]) / 2;
  EXPECT_EQ(j["from"], "float32");
  EXPECT_EQ(j["encoding"], "log8");
  EXPECT_EQ(j["costs"], a.cost_ms.size());
  EXPECT_EQ(j["zeros"], 0);
  EXPECT_DOUBLE_EQ(j["relative_error"]["max"].get<double>(), e.back());
  EXPECT_DOUBLE_EQ(j["relative_error"]["median"].get<double>(), median);
  EXPECT_EQ(j["bytes_in"], fs::file_size(in));
  EXPECT_EQ(j["bytes_out"], fs::file_size(out));
  EXPECT_EQ(j["log8"]["lo_ms"].get<double>(), lo);
  EXPECT_EQ(j["log8"]["hi_ms"].get<double>(), hi);
  const double step = std::log(static_cast<double>(hi) / lo) / 254;
  EXPECT_NEAR(j["log8"]["step"].get<double>(), step, 1e-12 * step);
  EXPECT_LE(e.back(), std::expm1(step / 2) + std::ldexp(1.0, -23));  // half a step in log space
  EXPECT_NE(r.err.find("relative error per cost |decoded/original - 1|: max "), std::string::npos) << r.err;

  // Back to float32: the log8 costs exactly, no loss, and the chain of encodings in the header.
  const std::string back = (dir.path() / "back.bytrace").string();
  const auto k = testing::parse_stdout<nlohmann::json>(
      run_brickyard({"trace-encode", out, "--encoding", "float32", "--out", back, "--json"}));
  EXPECT_EQ(k["relative_error"]["max"], 0.0);
  EXPECT_EQ(read_trace(back).cost_ms, b.cost_ms);
  EXPECT_NE(read_trace(back).header.encoded_from.find("; that one encoded from float32 trace " + in),
            std::string::npos);
}

TEST(TraceEncode, RefusesBadInputWithOneLineAndWritesNothing) {
  const TempDir dir;
  const std::string in = capture(dir);
  const std::string out = (dir.path() / "o.bytrace").string();
  const std::string junk = dir.write("junk.bytrace", "not a trace at all, but long enough to hold the fixed header");
  EXPECT_EQ(expect_input_error(run_brickyard({"trace-encode", in, "--encoding", "log4", "--out", out})),
            "--encoding: expected log8, float16 or float32, got 'log4'");
  EXPECT_NE(expect_input_error(run_brickyard({"trace-encode", "--encoding", "log8", "--out", out}))
                .find("expected a "
                      "trace file "
                      "IN"),
            std::string::npos);
  EXPECT_NE(expect_input_error(run_brickyard({"trace-encode", in, "--out", out})).find("expected --encoding"),
            std::string::npos);
  EXPECT_NE(expect_input_error(run_brickyard({"trace-encode", in, "--encoding", "log8"})).find("expected --out"),
            std::string::npos);
  EXPECT_EQ(expect_input_error(run_brickyard({"trace-encode", junk, "--encoding", "log8", "--out", out})),
            junk + ": not a brickyard trace (magic 'BRICKYTR' missing)");
  expect_input_error(run_brickyard({"trace-encode", in, "--encoding", "log8", "--out", in, "--force"}));  // IN itself
  EXPECT_FALSE(fs::exists(out));

  // An existing OUT is kept without --force and replaced with it.
  const std::string kept = dir.write("kept.bytrace", "earlier");
  EXPECT_NE(expect_input_error(run_brickyard({"trace-encode", in, "--encoding", "log8", "--out", kept})).find(kept),
            std::string::npos);
  EXPECT_EQ(read_file(kept), "earlier");
  EXPECT_EQ(run_brickyard({"trace-encode", in, "--encoding", "log8", "--out", kept, "--force"}).exit_code, 0);
  EXPECT_EQ(read_trace_summary(kept).encoding, CostEncoding::log8);

  // A capture does not write log8, nor continue a log8 trace; both point to what to do instead.
  const std::string t8 = (dir.path() / "t8.bytrace").string();
  EXPECT_NE(expect_input_error(run_brickyard({"trace", "--backend", "cpu", "--volume", "64", "--brick-size", "32",
                                              "--encoding", "log8", "--out", t8}))
                .find("--encoding: expected float16 or float32, got 'log8' (its range is the whole capture's: convert "
                      "the finished trace with brickyard trace-encode)"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(t8));
  EXPECT_NE(expect_input_error(run_brickyard({"trace", "--backend", "cpu", "--volume", "64", "--brick-size", "32",
                                              "--image", "32", "--min-edge", "2", "--frames", "8", "--warmup", "0",
                                              "--encoding", "float32", "--resume", kept}))
                .find("--resume " + kept + ": expected a capture's float16 or float32 trace, got a log8 one"),
            std::string::npos);
}

}  // namespace
}  // namespace brickyard
