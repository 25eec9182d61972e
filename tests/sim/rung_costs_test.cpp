// The cost rungs beside the ray-counted model: closed form, content-aware (sim/rung_costs.hpp), and the per-job
// comparison with a reference trace.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/cost_model.hpp"
#include "core/trace.hpp"
#include "sim/rung_costs.hpp"
#include "sim/simulator.hpp"
#include "tests/support/trace_fixture.hpp"

namespace brickyard {
namespace {

// A volume of one value everywhere whose transfer function gives every sample the opacity `alpha`; counts the voxels
// it is asked for.
std::shared_ptr<ContentVolume> uniform_volume(Extent3 e, double alpha, std::shared_ptr<std::atomic<long>> calls) {
  auto v = std::make_shared<ContentVolume>();
  v->key = "uniform " + std::to_string(alpha);
  v->extent = e;
  v->value = [calls](std::int64_t, std::int64_t, std::int64_t) {
    if (calls) ++*calls;
    return 0.5;
  };
  v->opacity = {alpha, alpha};
  v->ert_opacity = 0.99;
  return v;
}

// An eye on the x axis looking along +x at the middle of a 64³ volume, far enough that the rays are almost parallel.
Camera axis_camera() { return make_camera(CameraPose{{-2000, 32, 32}, {32, 32, 32}}, 2.0, 16, 16); }

TEST(ContentRung, WithoutAGridItCountsTheRaysAndSamplesTraceBoxCounts) {
  const Camera cam = make_camera(CameraPose{{-80, 70, 90}, {32, 32, 32}}, 30, 64, 48);
  const std::vector<Box3> boxes{{{0, 0, 0}, {64, 64, 64}}, {{0, 0, 0}, {32, 64, 64}}, {{16, 8, 40}, {48, 24, 64}}};
  for (const int s : {1, 4, 7}) {
    std::vector<RayStats> out(boxes.size());
    trace_boxes_content(cam, boxes, 1.0, s, nullptr, termination_depth(0.99), out);
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      const RayStats ref = trace_box(cam, boxes[b], 1.0, s);  // core's independent implementation
      EXPECT_EQ(out[b].rays, ref.rays) << "box " << b << " subsample " << s;
      EXPECT_EQ(out[b].samples, ref.samples) << "box " << b << " subsample " << s;
    }
  }
}

TEST(ContentRung, ARayStopsWhereEarlyRayTerminationStopsItInsideItsOwnJob) {
  // Opacity 0.1 per sample: the transmittance after n samples is 0.9^n, which first falls to 0.01 or below at
  // n = 44 (0.9^43 = 0.0108, 0.9^44 = 0.0097; by hand). A 64-voxel-deep box seen along x therefore takes about 44
  // samples per ray instead of 64 (the continuous optical depth lands within one sample of that).
  const Extent3 e{64, 64, 64};
  const auto volume = uniform_volume(e, 0.1, nullptr);
  const OpacityGrid grid(*volume, 8, 2, 1.0, 1);
  const Camera cam = axis_camera();
  const std::vector<Box3> boxes{{{0, 0, 0}, {64, 64, 64}}, {{0, 0, 0}, {32, 64, 64}}, {{32, 0, 0}, {64, 64, 64}}};
  std::vector<RayStats> out(boxes.size());
  trace_boxes_content(cam, boxes, 1.0, 1, &grid, termination_depth(0.99), out);
  ASSERT_GT(out[0].rays, 0);
  const double per_ray = out[0].samples / out[0].rays;
  EXPECT_GE(per_ray, 43.0);
  EXPECT_LE(per_ray, 45.0);
  EXPECT_GE(out[0].longest, 43.0);
  EXPECT_LE(out[0].longest, 45.0);
  // Each 32-deep half holds too little opacity to stop a ray (0.9^32 = 0.034): all its samples count, and the far
  // half is not made cheaper by the near one in front of it: the raycaster's termination is local to a job.
  EXPECT_NEAR(out[1].samples / out[1].rays, 32.0, 1.0);
  EXPECT_NEAR(out[2].samples / out[2].rays, 32.0, 1.0);
  EXPECT_EQ(out[1].samples, out[2].samples);
}

TEST(ContentRung, TheOpacityGridEvaluatesAFewVoxelsPerCellAndNotTheVolume) {
  const auto calls = std::make_shared<std::atomic<long>>(0);
  const auto volume = uniform_volume({64, 64, 48}, 0.1, calls);
  const OpacityGrid grid(*volume, 16, 2, 1.0, 3);
  // 4 × 4 × 3 cells of 2³ voxels each (by hand), against 196608 voxels of the volume.
  EXPECT_EQ(calls->load(), 4 * 4 * 3 * 8);
  EXPECT_EQ(grid.cells(), (std::array<std::int32_t, 3>{4, 4, 3}));
  // −ln(1 − 0.1) per voxel of path, at step 1.
  EXPECT_NEAR(grid.extinction(3, 2, 1), -std::log(0.9), 1e-6);
}

TEST(ContentRung, TheOpacityGridIsTheSameOnAnyThreadCount) {
  auto v = std::make_shared<ContentVolume>();
  v->key = "ramp";
  v->extent = {40, 33, 27};
  v->value = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return static_cast<double>(i + 2 * j + 3 * k) / 200;
  };
  v->opacity = {0.0, 0.02, 0.3};
  const OpacityGrid one(*v, 8, 3, 0.5, 1), three(*v, 8, 3, 0.5, 3);
  ASSERT_EQ(one.cells(), three.cells());
  for (std::int32_t z = 0; z < one.cells()[2]; ++z)
    for (std::int32_t y = 0; y < one.cells()[1]; ++y)
      for (std::int32_t x = 0; x < one.cells()[0]; ++x) EXPECT_EQ(one.extinction(x, y, z), three.extinction(x, y, z));
}

TEST(ClosedFormRung, ABoxSeenAlongAnAxisHasItsDepthAsItsLongestRay) {
  const Camera cam = axis_camera();
  RungParams p;
  p.kind = RungKind::closed_form;
  p.step = 0.5;
  const std::vector<Box3> boxes{{{0, 0, 0}, {40, 64, 64}}};
  std::vector<RayStats> out(1);
  rung_features(p, cam, boxes, out);
  EXPECT_EQ(out[0].longest, 80.0);  // 40 voxels deep at 2 samples per voxel
  EXPECT_EQ(out[0].samples, estimate_box(cam, boxes[0], 0.5).samples);
}

SimConfig small_scene() {
  SimConfig c;
  c.scene.volume = {64, 64, 64};
  c.scene.brick_size = 32;
  c.scene.image_width = 32;
  c.scene.image_height = 32;
  c.camera.frames = 4;
  c.cluster.devices = 2;
  c.cluster.memory_mib = {2};
  c.cluster.reserve_mib = 0;
  c.policy.limits.max_depth = 1;
  return c;
}

TEST(CostRungs, ARungTheSceneDoesNotNameIsNeverBuilt) {
  const auto calls = std::make_shared<std::atomic<long>>(0);
  SimConfig c = small_scene();
  c.costs.content = uniform_volume(c.scene.volume, 0.1, calls);  // handed over, but the source is the model
  const RunResult model = simulate(c);
  EXPECT_EQ(calls->load(), 0);
  c.costs.content.reset();
  const RunResult plain = simulate(c);
  EXPECT_EQ(model.metrics.events, plain.metrics.events);
  EXPECT_EQ(model.metrics.mean_max_render_ms, plain.metrics.mean_max_render_ms);
  EXPECT_EQ(plain.metrics.job_errors, 0);
}

TEST(CostRungs, TheContentRungRunsAndItsOpaqueVolumeIsCheaperThanATransparentOne) {
  SimConfig c = small_scene();
  c.costs.source = CostSourceKind::content;
  c.costs.subsample = 2;
  c.costs.cell = 8;
  c.costs.coefficients = {.alpha = 1e-3, .beta = 0, .gamma = 0, .delta = 0};
  c.costs.content = uniform_volume(c.scene.volume, 0.5, nullptr);
  const RunResult opaque = simulate(c);
  c.costs.content = uniform_volume(c.scene.volume, 1e-6, nullptr);
  const RunResult clear = simulate(c);
  ASSERT_EQ(opaque.metrics.frames, 4);
  EXPECT_GT(clear.metrics.mean_max_render_ms, 0);
  // At opacity 0.5 a ray stops after 7 samples (0.5^7 < 0.01); the 32-voxel bricks seen here are deeper than that.
  EXPECT_LT(opaque.metrics.mean_max_render_ms, 0.5 * clear.metrics.mean_max_render_ms);
}

TEST(CostRungs, AReferenceChangesNothingButReportsEachJobsErrorAgainstIt) {
  SimConfig c = small_scene();
  c.costs.source = CostSourceKind::closed_form;
  const RunResult plain = simulate(c);
  // The reference: the closed form's own costs written as a trace, so every job's error is 0 (up to float rounding).
  RungParams p;
  p.kind = RungKind::closed_form;
  p.volume = c.scene.volume;
  p.brick_size = c.scene.brick_size;
  p.image_width = c.scene.image_width;
  p.image_height = c.scene.image_height;
  p.camera = c.camera;
  p.camera.volume = c.scene.volume;
  p.coefficients = c.costs.coefficients;
  p.limits = c.policy.limits;
  RungCosts costs(p);
  Trace t = costs.shape();
  t.header = hand_built_header(c, t.frames, 1);
  for (std::int32_t f = 0; f < t.frames; ++f) {
    const float* row = costs.frame_costs(f);
    t.cost_ms.insert(t.cost_ms.end(), row, row + t.boxes.size());
  }
  const std::string path = write_test_trace(t, "rung_reference");
  c.costs.reference_path = path;
  const RunResult compared = simulate(c);
  EXPECT_EQ(compared.metrics.events, plain.metrics.events);
  EXPECT_EQ(compared.metrics.mean_max_render_ms, plain.metrics.mean_max_render_ms);
  EXPECT_GT(compared.metrics.job_errors, 0);
  EXPECT_EQ(compared.metrics.job_error_median, 0.0);
  EXPECT_EQ(compared.metrics.job_error_p95, 0.0);
  // Twice the closed form's coefficients: every job's cost doubles, an error of exactly 100% against the reference.
  c.costs.coefficients.alpha *= 2;
  c.costs.coefficients.gamma *= 2;
  const RunResult doubled = simulate(c);
  EXPECT_NEAR(doubled.metrics.job_error_median, 1.0, 1e-6);
}

TEST(CostRungs, TheLongestRayCoefficientIsRefusedWhereNoRungCountsIt) {
  SimConfig c = small_scene();
  c.costs.coefficients.delta = 1e-4;
  EXPECT_THROW(simulate(c), std::invalid_argument);
  c.costs.source = CostSourceKind::content;  // without a volume
  c.costs.coefficients.delta = 0;
  EXPECT_THROW(simulate(c), std::invalid_argument);
}

}  // namespace
}  // namespace brickyard
