// brickyard trace --resume on the built binary with the CPU reference raycaster: a capture cut off by its time limit,
// or killed with SIGKILL after a checkpoint, continued to the end. Host-clock timings differ between any two
// captures, so what must equal a capture in one go is everything but the new frames' times: the boxes, the poses of
// every frame and the header, and the frames kept keep their measured costs exactly (float32 encoding).
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "core/trace.hpp"

namespace brickyard {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::expect_input_error;
using testing::run_brickyard;
using testing::TempDir;
using Args = std::vector<std::string>;

// 8 bricks of 32³ in 64³, a 32² image, 10 frames: some 50 ms a frame here.
Args capture(const std::string& out, Args extra) {
  Args a{"trace", "--backend", "cpu", "--volume", "64", "--brick-size", "32",     "--image", "32", "--min-edge",
         "2",     "--frames",  "10",  "--warmup", "0",  "--encoding",   "float32"};
  if (!out.empty()) a.insert(a.end(), {"--out", out});
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The continued trace against the one in one go and the part it continued.
void expect_continued(const Trace& done, const Trace& whole, const Trace& part) {
  EXPECT_EQ(done.frames, 10);
  EXPECT_EQ(done.header.camera.frames, 10);
  EXPECT_EQ(done.boxes, whole.boxes);
  EXPECT_EQ(done.brick_offset, whole.brick_offset);
  EXPECT_EQ(done.poses, whole.poses);
  EXPECT_EQ(done.header.renderer, whole.header.renderer);
  EXPECT_EQ(done.header.volume_source, whole.header.volume_source);
  ASSERT_LT(part.frames, 10);
  ASSERT_GE(part.frames, 1);
  for (std::int32_t f = 0; f < part.frames; ++f) {
    for (std::size_t b = 0; b < part.boxes.size(); ++b) ASSERT_EQ(done.cost(f, b), part.cost(f, b)) << f << " " << b;
  }
  for (const float c : done.cost_ms) EXPECT_GT(c, 0.0F);  // every frame measured
}

TEST(TraceResume, ACaptureCutOffByItsTimeLimitIsContinuedToTheWholePath) {
  const TempDir dir;
  const std::string whole = (dir.path() / "whole.bytrace").string();
  const std::string t = (dir.path() / "t.bytrace").string();
  ASSERT_EQ(run_brickyard(capture(whole, {})).exit_code, 0);
  const CommandResult cut = run_brickyard(capture(t, {"--time-limit", "0.000001"}));
  ASSERT_EQ(cut.exit_code, 0) << cut.err;
  const Trace part = read_trace(t);
  ASSERT_EQ(part.frames, 1);
  const CommandResult r = run_brickyard(capture("", {"--resume", t}));  // --out: the file continued
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("continuing " + t + " after its 1 of 10 frames"), std::string::npos) << r.err;
  expect_continued(read_trace(t), read_trace(whole), part);

  // A finished capture, one of another scene or more frames than asked are refused, naming what differs.
  EXPECT_NE(expect_input_error(run_brickyard(capture("", {"--resume", t}))).find("got one with all 10 frames"),
            std::string::npos);
  const std::string other = (dir.path() / "other.bytrace").string();
  ASSERT_EQ(run_brickyard(capture(other, {"--time-limit", "0.000001"})).exit_code, 0);
  Args bricks = capture("", {"--resume", other});
  bricks[6] = "16";  // --brick-size
  EXPECT_NE(expect_input_error(run_brickyard(bricks))
                .find("--resume " + other +
                      ": expected a trace this capture continues, got one whose "
                      "brick_size: 32 in the trace, 16 now"),
            std::string::npos);
  Args frames = capture("", {"--resume", t});
  frames[12] = "5";  // --frames
  EXPECT_NE(expect_input_error(run_brickyard(frames)).find("frames: 10 in the trace, 5 now"), std::string::npos);
}

TEST(TraceResume, ACaptureKilledAfterACheckpointIsContinuedFromIt) {
  const TempDir dir;
  const std::string whole = (dir.path() / "whole.bytrace").string();
  const std::string t = (dir.path() / "t.bytrace").string();
  const std::string done = (dir.path() / "done.bytrace").string();
  ASSERT_EQ(run_brickyard(capture(whole, {})).exit_code, 0);
  // A checkpoint after every frame; killed once one is on disk.
  const CommandResult killed = run_brickyard(capture(t, {"--checkpoint", "0"}), {}, [&](int pid, const std::string&) {
    if (!fs::exists(t)) return true;
    kill(pid, SIGKILL);
    return false;
  });
  ASSERT_EQ(killed.exit_code, 128 + SIGKILL) << killed.err;
  const Trace part = read_trace(t);  // whole: a checkpoint is written aside and renamed
  const CommandResult r = run_brickyard(capture(done, {"--resume", t}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_continued(read_trace(done), read_trace(whole), part);
  EXPECT_EQ(read_trace(t).frames, part.frames);  // the trace continued into another --out stays as it was
}

}  // namespace
}  // namespace brickyard
