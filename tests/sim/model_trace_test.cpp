#include "sim/model_trace.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "sim/trace_cost_source.hpp"
#include "uneven_model_scene.hpp"

namespace brickyard {
namespace {

// Bricks of 24 voxels: edge bricks of 16.
ModelTraceParams small_params(int subsample, CostCoefficients k) { return uneven_model_params(24, subsample, k, 6); }

class ModelTraceMatchesTraceBox : public testing::TestWithParam<int> {};

// The one-pass tracer is trace_box for every box at once: the same rays, samples and rays per box.
TEST_P(ModelTraceMatchesTraceBox, ForEveryBoxAndFrame) {
  const int s = GetParam();
  const Trace samples = model_trace(small_params(s, {1, 0, 0}));
  const Trace rays = model_trace(small_params(s, {0, 1, 0}));
  const ModelTraceParams p = small_params(s, {1, 0, 0});
  const BrickGrid grid(p.volume, p.brick_size);
  const std::vector<CameraPose> poses = camera_path(p.camera);
  ASSERT_EQ(samples.frames, 6);
  std::int64_t compared = 0;
  for (std::int32_t f = 0; f < samples.frames; ++f) {
    const Camera cam = make_camera(poses[static_cast<std::size_t>(f)], p.fov_y_deg, p.image_width, p.image_height);
    for (std::size_t b = 0; b < samples.boxes.size(); ++b) {
      const RayStats want = trace_box(cam, to_world(job_voxels(grid, samples.boxes[b])), p.step, s);
      ASSERT_EQ(samples.cost(f, b), static_cast<float>(want.samples)) << describe(samples.boxes[b]) << " frame " << f;
      ASSERT_EQ(rays.cost(f, b), static_cast<float>(want.rays)) << describe(samples.boxes[b]) << " frame " << f;
      compared += want.rays > 0;
    }
  }
  EXPECT_GT(compared, 100);  // the camera saw the volume
}

INSTANTIATE_TEST_SUITE_P(Subsample, ModelTraceMatchesTraceBox, testing::Values(1, 3));

TEST(ModelTrace, CostIsAlphaSamplesPlusBetaRaysPlusGamma) {
  const Trace s = model_trace(small_params(2, {1, 0, 0}));
  const Trace r = model_trace(small_params(2, {0, 1, 0}));
  const Trace c = model_trace(small_params(2, {1e-3, 2e-2, 0.5}));
  for (std::int32_t f = 0; f < c.frames; ++f) {
    for (std::size_t b = 0; b < c.boxes.size(); ++b) {
      EXPECT_FLOAT_EQ(c.cost(f, b), static_cast<float>(1e-3 * s.cost(f, b) + 2e-2 * r.cost(f, b) + 0.5));
    }
  }
}

TEST(ModelTrace, HoldsEveryReachableBoxOfEveryBrickRootFirst) {
  const ModelTraceParams p = small_params(2, {1, 0, 0});
  const ModelTraceBuilder builder(p);
  const Trace& t = builder.shape();
  const BrickGrid grid(p.volume, p.brick_size);
  ASSERT_EQ(t.brick_offset.size(), static_cast<std::size_t>(grid.brick_count()) + 1);
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    const auto first = static_cast<std::size_t>(t.brick_offset[static_cast<std::size_t>(b)]);
    EXPECT_EQ(t.boxes[first], (JobBox{BrickId(b), {0, 0, 0}, {0, 0, 0}}));
  }
  // Every split the rule can make from a box in the trace leads to boxes in the trace.
  const BoxIndex index(t);
  for (const JobBox& box : t.boxes) {
    const VoxelBox v = job_voxels(grid, box);
    for (int a = 0; a < 3; ++a) {
      if (split_axis(v, Vec3{a == 0 ? 1.0 : 0.0, a == 1 ? 1.0 : 0.0, a == 2 ? 1.0 : 0.0}) != a) continue;
      if (!can_split(v, box.depth(), a, p.limits)) continue;
      for (const JobBox& half : split_job(box, a)) EXPECT_GE(index.find(half), 0) << describe(half);
    }
  }
  EXPECT_EQ(t.header.max_depth, 4);
  EXPECT_EQ(t.header.brick_size, 24);
}

TEST(ModelTrace, FramesBuiltOnTwoThreadsEqualFramesBuiltOnOne) {
  const ModelTraceParams p = small_params(1, {1e-3, 1e-2, 0.1});
  const Trace one = model_trace(p);
  ModelTraceBuilder two(p);
  std::thread a([&] { two.compute_frames(0, 3); });
  std::thread b([&] { two.compute_frames(3, 6); });
  a.join();
  b.join();
  EXPECT_EQ(two.trace().cost_ms, one.cost_ms);
}

TEST(ModelTrace, RefusesACameraPathForAnotherVolume) {
  ModelTraceParams p = small_params(1, {1, 0, 0});
  p.camera.volume = {64, 48, 41};
  EXPECT_THROW(ModelTraceBuilder{p}, std::invalid_argument);
}

}  // namespace
}  // namespace brickyard
