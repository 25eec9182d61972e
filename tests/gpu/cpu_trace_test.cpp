// Trace capture with the CPU reference timer: the whole pipeline (layout, path, timing, writing) without a GPU.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "gpu/trace_capture.hpp"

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
  const std::string path = (std::filesystem::temp_directory_path() / "brickyard_cpu_trace.bytrace").string();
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

}  // namespace
}  // namespace brickyard::gpu
