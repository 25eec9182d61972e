// Trace capture with the CPU reference timer: the whole pipeline (layout, path, timing, writing) without a GPU.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "gpu/trace_capture.hpp"
#include "tests/support/temp_path.hpp"

namespace brickyard::gpu {
namespace {

TEST(TraceLayout, TimesEveryBoxOnceRoundRobinOverTheBricks) {
  const BrickGrid grid({60, 60, 40}, 20);
  const TraceLayout l = trace_layout(grid, 3, SplitLimits{});
  ASSERT_EQ(l.timing_order.size(), l.boxes.size());
  EXPECT_EQ(std::set<std::size_t>(l.timing_order.begin(), l.timing_order.end()).size(), l.boxes.size());
  for (std::size_t i = 1; i < l.timing_order.size(); ++i) {
    EXPECT_NE(l.boxes[l.timing_order[i]].brick, l.boxes[l.timing_order[i - 1]].brick) << i;
  }
}

// 8 cube bricks of 12 in 24³, 3 frames of 24×16, every box within 2 levels.
constexpr Extent3 kVol{24, 24, 24};
CaptureParams small_capture(int warmup_frames) {
  CaptureParams p;
  p.header.gpu = "cpu";
  p.header.volume = kVol;
  p.header.voxel_bytes = 1;
  p.header.brick_size = 12;
  p.header.image_width = 24;
  p.header.image_height = 16;
  p.header.fov_y_deg = 40;
  p.header.step = 1.0;
  p.header.camera.frames = 3;
  p.header.max_depth = 2;
  p.header.limits.max_depth = 2;
  p.header.limits.min_edge = 2;  // 12 → 6 → 3
  p.warmup_frames = warmup_frames;
  return p;
}

TEST(CaptureTrace, WritesAReadableTraceWithOneCostPerFrameAndBox) {
  const HostVolume v = generate_volume({ProceduralKind::shells, 1}, kVol, VoxelType::uint8);
  const BrickGrid grid(kVol, 12);
  const CpuRaycaster rc(v, grid);
  CaptureParams p = small_capture(0);
  int calls = 0;
  p.progress = [&calls](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 3);
    EXPECT_EQ(done, calls);
  };
  RenderSettings s;
  CpuJobTimer timer(rc, s);
  const Trace t = capture_trace(p, timer);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(t.frames, 3);
  EXPECT_EQ(t.boxes.size(), 8u * 1 + 8u * 6 + 8u * 12);  // 8 cube bricks, depth ≤ 2
  EXPECT_EQ(t.poses.size(), 3u);
  const std::string path = test::unique_temp_path("brickyard_cpu_trace.bytrace").string();
  write_trace(path, t, CostEncoding::float16);
  const Trace r = read_trace(path);
  EXPECT_EQ(r.boxes, t.boxes);
  for (const float c : r.cost_ms) EXPECT_TRUE(std::isfinite(c) && c >= 0);
  std::filesystem::remove(path);
}

// A timer whose "time" names the job it timed and the frame: the trace must store each under the box it belongs to,
// whatever order the layout times the boxes in.
class LabellingTimer final : public JobTimer {
 public:
  void time(const Camera&, std::span<const JobSpec> jobs, std::span<float> ms_out) override {
    for (std::size_t i = 0; i < jobs.size(); ++i) ms_out[i] = label(calls_, jobs[i]);
    ++calls_;
  }
  // Distinct for distinct boxes of the 24³ volume (corners < 24, edges 3, 6 or 12) and exact in float.
  static float label(int call, const JobSpec& j) {
    std::int64_t code = 0;
    for (int a = 2; a >= 0; --a) code = code * 4 + (j.box.hi[a] - j.box.lo[a]) / 3 - 1;
    for (int a = 2; a >= 0; --a) code = code * 24 + j.box.lo[a];
    return static_cast<float>(call * 1000000 + code);
  }

 private:
  int calls_{0};
};

TEST(CaptureTrace, StoresEveryTimingUnderTheBoxAndFrameItWasMeasuredFor) {
  const CaptureParams p = small_capture(2);  // calls 0 and 1 are the warm-up; frame f is call f + 2
  LabellingTimer timer;
  const Trace t = capture_trace(p, timer);
  ASSERT_EQ(t.frames, 3);
  const BrickGrid grid(kVol, 12);
  ASSERT_GT(t.boxes.size(), 8u);
  std::set<float> labels;
  for (std::size_t b = 0; b < t.boxes.size(); ++b)
    labels.insert(LabellingTimer::label(0, {t.boxes[b].brick, job_voxels(grid, t.boxes[b])}));
  ASSERT_EQ(labels.size(), t.boxes.size());  // so a box given another box's timing is caught
  for (std::int32_t f = 0; f < t.frames; ++f) {
    for (std::size_t b = 0; b < t.boxes.size(); ++b) {
      const JobSpec j{t.boxes[b].brick, job_voxels(grid, t.boxes[b])};
      ASSERT_EQ(t.cost(f, b), LabellingTimer::label(f + 2, j)) << "frame " << f << ", box " << b;
    }
  }
}

// A timer whose "time" depends only on the camera and the job (not on how many calls came before): what a capture in
// one go and one cut off and continued must then agree on exactly.
class PoseTimer final : public JobTimer {
 public:
  void time(const Camera& cam, std::span<const JobSpec> jobs, std::span<float> ms_out) override {
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      ms_out[i] = static_cast<float>(cam.eye.x * 3 + cam.eye.y * 5 + cam.eye.z * 7) +
                  LabellingTimer::label(0, jobs[i]) / 1000.0F;
    }
  }
};

void expect_same_trace(const Trace& a, const Trace& b) {
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.header.camera.frames, b.header.camera.frames);
  EXPECT_EQ(a.boxes, b.boxes);
  EXPECT_EQ(a.brick_offset, b.brick_offset);
  EXPECT_EQ(a.poses, b.poses);
  ASSERT_EQ(a.cost_ms.size(), b.cost_ms.size());
  for (std::size_t i = 0; i < a.cost_ms.size(); ++i) ASSERT_EQ(a.cost_ms[i], b.cost_ms[i]) << i;
}

// A capture cut off by its time limit after each frame and continued each time from what it kept, or continued
// from a checkpoint (what a lost machine leaves), finishes with the trace of a capture in one go, frame for frame.
TEST(CaptureTrace, ACaptureCutOffAndContinuedEqualsOneInOneGoFrameForFrame) {
  CaptureParams p = small_capture(1);
  p.header.camera.frames = 5;
  PoseTimer timer;
  const Trace whole = capture_trace(p, timer);
  ASSERT_EQ(whole.frames, 5);
  ASSERT_NE(whole.cost(0, 0), whole.cost(1, 0));  // the frames differ, so a frame out of place is caught

  CaptureParams cut = p;
  cut.time_limit_s = 1e-12;  // every call times one frame
  Trace part = capture_trace(cut, timer);
  ASSERT_EQ(part.frames, 1);
  EXPECT_EQ(part.header.camera.frames, 1);
  for (int calls = 1; part.frames < 5; ++calls) {
    ASSERT_LT(calls, 5);
    cut.resume = &part;
    Trace next = capture_trace(cut, timer);
    ASSERT_EQ(next.frames, part.frames + 1);
    ASSERT_FALSE(resume_mismatch(part.header, part.frames, p.header));
    part = std::move(next);
  }
  expect_same_trace(part, whole);

  // Checkpoints after every frame: each a prefix of the path; continuing from the second equals the whole.
  CaptureParams checked = p;
  checked.checkpoint_s = 0;
  std::vector<Trace> checkpoints;
  checked.checkpoint = [&](const Trace& t) { checkpoints.push_back(t); };
  expect_same_trace(capture_trace(checked, timer), whole);
  ASSERT_EQ(checkpoints.size(), 4u);  // after frames 1 to 4; the last frame is the finished trace
  for (std::size_t c = 0; c < checkpoints.size(); ++c) EXPECT_EQ(checkpoints[c].frames, static_cast<int>(c) + 1);
  CaptureParams again = p;
  again.resume = &checkpoints[1];
  expect_same_trace(capture_trace(again, timer), whole);
}

TEST(CaptureTrace, ATraceOfAnotherCaptureIsNotContinuedAndTheFieldIsNamed) {
  const CaptureParams p = small_capture(0);
  TraceHeader other = p.header;
  EXPECT_FALSE(resume_mismatch(other, 2, p.header));
  other.date = "another day";
  other.command = "another command";
  EXPECT_FALSE(resume_mismatch(other, 2, p.header));  // what may differ between the parts of one capture
  other.brick_size = 6;
  EXPECT_EQ(resume_mismatch(other, 2, p.header), "brick_size: 6 in the trace, 12 now");
  other = p.header;
  other.camera.seed = 7;
  EXPECT_EQ(resume_mismatch(other, 2, p.header), "camera.seed: 7 in the trace, 1 now");
  other = p.header;
  other.renderer = "cuda raycaster";
  EXPECT_EQ(resume_mismatch(other, 2, p.header), "renderer: cuda raycaster in the trace,  now");
  EXPECT_EQ(resume_mismatch(p.header, 4, p.header), "frames: 4 in the trace, 3 now");
  // A trace whose boxes are not this capture's is refused by the capture itself.
  CaptureParams deeper = small_capture(0);
  deeper.header.max_depth = deeper.header.limits.max_depth = 1;
  PoseTimer timer;
  const Trace shallow = capture_trace(deeper, timer);
  CaptureParams q = p;
  q.resume = &shallow;
  EXPECT_THROW(capture_trace(q, timer), TraceError);
}

}  // namespace
}  // namespace brickyard::gpu
