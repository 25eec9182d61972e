// Camera path and cost model speed. BM_CameraPath/5000 is the paper's path (goal ≤ 0.5 s). The trace benchmarks
// use the paper's setup (1024³ volume, 352³ bricks, 1024² image, 30°, step 1) seen from frame 100 of the default
// path; items are traced ray–box pairs, so items_per_second gives the cost per ray–box.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/cost_model.hpp"

namespace brickyard {
namespace {

void BM_CameraPath(benchmark::State& state) {
  CameraPathParams params;
  params.frames = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(camera_path(params));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_CameraPath)->Arg(5000)->Unit(benchmark::kMillisecond);

Camera paper_camera() {
  CameraPathParams params;
  params.frames = 101;
  return make_camera(camera_path(params).back(), 30, 1024, 1024);
}

// The 27 bricks, each cut into its 8 octants: about the number of jobs a frame of the simulator prices.
std::vector<Box3> paper_jobs() {
  const BrickGrid grid({1024, 1024, 1024}, 352);
  std::vector<Box3> boxes;
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    const Box3 brick = to_world(grid.voxels(BrickId{b}));
    const Vec3 mid = (brick.lo + brick.hi) * 0.5;
    for (int c = 0; c < 8; ++c) {
      Box3 box = brick;
      for (int a = 0; a < 3; ++a) ((c >> a) & 1 ? box.lo : box.hi)[a] = mid[a];
      boxes.push_back(box);
    }
  }
  return boxes;
}

// Traced ray–box pairs: the blocks trace_box loops over (its footprint, one block of margin).
std::int64_t traced_rays(const Camera& cam, const Box3& box, int s) {
  const ScreenRect r = screen_footprint(cam, box);
  if (r.pixels() == 0) return 0;
  const auto blocks = [s](int p0, int p1, int n) {
    return std::min((n + s - 1) / s, (p1 + 1 + s - 1) / s) - std::max(0, (p0 - 1) / s);
  };
  return static_cast<std::int64_t>(blocks(r.x0, r.x1, cam.width)) * blocks(r.y0, r.y1, cam.height);
}

// One brick in the middle of the volume.
void BM_TraceBox(benchmark::State& state) {
  const Camera cam = paper_camera();
  const int s = static_cast<int>(state.range(0));
  const Box3 brick{{352, 352, 352}, {704, 704, 704}};
  for (auto _ : state) benchmark::DoNotOptimize(trace_box(cam, brick, 1.0, s));
  state.SetItemsProcessed(state.iterations() * traced_rays(cam, brick, s));
}
BENCHMARK(BM_TraceBox)->Arg(1)->Arg(8)->Unit(benchmark::kMicrosecond);

// A frame's 216 jobs priced one trace_box call at a time (how ModelCostSource prices them)…
void BM_TraceBoxFrame(benchmark::State& state) {
  const Camera cam = paper_camera();
  const int s = static_cast<int>(state.range(0));
  const std::vector<Box3> boxes = paper_jobs();
  std::int64_t rays = 0;
  for (const Box3& b : boxes) rays += traced_rays(cam, b, s);
  for (auto _ : state) {
    for (const Box3& b : boxes) benchmark::DoNotOptimize(trace_box(cam, b, 1.0, s));
  }
  state.SetItemsProcessed(state.iterations() * rays);
}
BENCHMARK(BM_TraceBoxFrame)->Arg(8)->Unit(benchmark::kMicrosecond);

// …and in one trace_boxes call that sets every ray up once.
void BM_TraceBoxesFrame(benchmark::State& state) {
  const Camera cam = paper_camera();
  const int s = static_cast<int>(state.range(0));
  const std::vector<Box3> boxes = paper_jobs();
  std::vector<RayStats> out(boxes.size());
  std::int64_t rays = 0;
  for (const Box3& b : boxes) rays += traced_rays(cam, b, s);
  for (auto _ : state) {
    trace_boxes(cam, boxes, 1.0, s, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * rays);
}
BENCHMARK(BM_TraceBoxesFrame)->Arg(8)->Arg(4)->Unit(benchmark::kMicrosecond);

void BM_TraceEstimateBoxFrame(benchmark::State& state) {
  const Camera cam = paper_camera();
  const std::vector<Box3> boxes = paper_jobs();
  for (auto _ : state) {
    for (const Box3& b : boxes) benchmark::DoNotOptimize(estimate_box(cam, b, 1.0));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(boxes.size()));
}
BENCHMARK(BM_TraceEstimateBoxFrame)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace brickyard
