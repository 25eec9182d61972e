#include "core/cost_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/camera.hpp"

namespace brickyard {
namespace {

const Box3 cube10{{0, 0, 0}, {10, 10, 10}};

// ---------------------------------------------------------------------------------------------------------------
// intersect_ray_box

struct AxisRay {
  int axis;
  double sign;
};

class AxisParallelRay : public ::testing::TestWithParam<AxisRay> {};

TEST_P(AxisParallelRay, EntersAndExitsAtTheFacesItCrosses) {
  const auto [axis, sign] = GetParam();
  Vec3 origin{5, 5, 5}, dir{};
  origin[axis] = sign > 0 ? -5 : 15;
  dir[axis] = sign;
  double t0 = -1, t1 = -1;
  ASSERT_TRUE(intersect_ray_box(origin, dir, cube10, t0, t1));
  EXPECT_EQ(t0, 5.0);
  EXPECT_EQ(t1, 15.0);
  // The same ray turned around misses.
  EXPECT_FALSE(intersect_ray_box(origin, dir * -1.0, cube10, t0, t1));
}

INSTANTIATE_TEST_SUITE_P(AllAxesBothWays, AxisParallelRay,
                         ::testing::Values(AxisRay{0, 1}, AxisRay{0, -1}, AxisRay{1, 1}, AxisRay{1, -1}, AxisRay{2, 1},
                                           AxisRay{2, -1}));

TEST(IntersectRayBox, ZeroDirectionComponentsGiveFiniteParametersOnAFacePlane) {
  // Origin on the plane x = 0 of the box's face, direction with exact zeros and a negative zero.
  for (const Vec3 dir : {Vec3{0, 1, 0}, Vec3{-0.0, 0, 1}, Vec3{0, -0.0, -1}}) {
    double t0 = NAN, t1 = NAN;
    ASSERT_TRUE(intersect_ray_box({0, 5, 5}, dir, cube10, t0, t1));
    EXPECT_EQ(t0, 0.0);
    EXPECT_EQ(t1, 5.0);
  }
  double t0 = NAN, t1 = NAN;
  EXPECT_FALSE(intersect_ray_box({-1e-300, 5, 5}, {0, 1, 0}, cube10, t0, t1));
}

TEST(IntersectRayBox, ARayInAFaceSharedByTwoBoxesBelongsToExactlyOne) {
  const Box3 left{{0, 0, 0}, {10, 10, 10}}, right{{10, 0, 0}, {20, 10, 10}};
  double t0 = 0, t1 = 0;
  EXPECT_FALSE(intersect_ray_box({10, -5, 5}, {0, 1, 0}, left, t0, t1));
  ASSERT_TRUE(intersect_ray_box({10, -5, 5}, {0, 1, 0}, right, t0, t1));
  EXPECT_EQ(t0, 5.0);
  EXPECT_EQ(t1, 15.0);
  // So along the edges of one box: the low–low edge counts, the high–high edge does not.
  EXPECT_TRUE(intersect_ray_box({-5, 0, 0}, {1, 0, 0}, cube10, t0, t1));
  EXPECT_FALSE(intersect_ray_box({-5, 10, 10}, {1, 0, 0}, cube10, t0, t1));
}

TEST(IntersectRayBox, ARayFromInsideEntersAtZero) {
  const Vec3 dir = normalize({1, 1, 1});
  double t0 = -1, t1 = -1;
  ASSERT_TRUE(intersect_ray_box({2, 3, 4}, dir, cube10, t0, t1));
  EXPECT_EQ(t0, 0.0);
  EXPECT_NEAR(t1, 6 * std::sqrt(3.0), 1e-12);  // leaves through z = 10 first
}

TEST(IntersectRayBox, RaysPassingBesideOrPointingAwayMiss) {
  double t0 = 0, t1 = 0;
  EXPECT_FALSE(intersect_ray_box({-5, 5, 5}, normalize({1, 2, 0}), cube10, t0, t1));  // y = 15 at x = 0
  EXPECT_FALSE(intersect_ray_box({-5, 12, 5}, {1, 0, 0}, cube10, t0, t1));            // parallel, outside
  EXPECT_FALSE(intersect_ray_box({20, 5, 5}, {1, 0, 0}, cube10, t0, t1));             // box behind
  EXPECT_FALSE(intersect_ray_box({-5, -5, -5}, normalize({-1, -1, -1}), cube10, t0, t1));
}

TEST(IntersectRayBox, ARayGrazingOnlyAnEdgeOrACornerMisses) {
  double t0 = 0, t1 = 0;
  // Through the edge x = y = 0 and on outside the box: zero length inside.
  EXPECT_FALSE(intersect_ray_box({-1, 1, 5}, normalize({1, -1, 0}), cube10, t0, t1));
  // Through the corner (0, 0, 0) only.
  EXPECT_FALSE(intersect_ray_box({-1, 1, -1}, normalize({1, -1, 1}), cube10, t0, t1));
  // Slightly inside the corner it hits.
  EXPECT_TRUE(intersect_ray_box({-1, 1.001, -1}, normalize({1, -1, 1}), cube10, t0, t1));
}

TEST(CostModel, ToWorldTurnsVoxelIndicesIntoTheirCubesCorners) {
  const Box3 b = to_world(VoxelBox{{1, 2, 3}, {4, 6, 9}});
  EXPECT_EQ(b.lo, (Vec3{1, 2, 3}));
  EXPECT_EQ(b.hi, (Vec3{4, 6, 9}));
}

// ---------------------------------------------------------------------------------------------------------------
// trace_box against an independent per-pixel loop

// Every pixel centre ray, the documented lattice count. With a power-of-two step, t / step is exact and equals
// t · (1/step), so this matches the implementation bit for bit if it traces exactly the pixel centres.
RayStats brute_force(const Camera& cam, const Box3& box, double step) {
  RayStats s;
  for (int py = 0; py < cam.height; ++py) {
    for (int px = 0; px < cam.width; ++px) {
      double t0 = 0, t1 = 0;
      if (!intersect_ray_box(cam.eye, cam.ray_dir(px, py), box, t0, t1)) continue;
      s.rays += 1;
      s.samples += std::ceil(t1 / step) - std::ceil(t0 / step);
    }
  }
  return s;
}

struct View {
  const char* name;
  CameraPose pose;
};

// Cameras around the 64³ test volume, including the hard cases for seams.
const std::vector<View>& views() {
  static const std::vector<View> v{
      {"Generic", {{-70, -45, 110}, {30, 35, 28}}},
      // The eye lies in the plane x = 32 of the split faces, and the view's centre column in that plane.
      {"EyeOnBrickPlane", {{32, -60, 30}, {32, 32, 32}}},
      // The centre pixel's ray runs exactly along the volume diagonal through the shared corner (32, 32, 32).
      {"CornerDirection", {{-50, -50, -50}, {64, 64, 64}}},
      // Looking straight down the shared edge x = y = 32 (view along −z: world up becomes +y).
      {"AxisAlignedDownASharedEdge", {{32, 32, 150}, {32, 32, 0}}},
      {"Close", {{70, 20, 40}, {30, 30, 30}}},
  };
  return v;
}

class TraceBoxView : public ::testing::TestWithParam<View> {
 protected:
  // Odd image sizes put a pixel centre exactly on the optical axis.
  [[nodiscard]] Camera camera() const { return make_camera(GetParam().pose, 40, 97, 73); }
};

TEST_P(TraceBoxView, SubsampleOneTracesExactlyEveryPixelCentre) {
  const Camera cam = camera();
  for (const Box3& box :
       {Box3{{0, 0, 0}, {64, 64, 64}}, Box3{{32, 0, 16}, {64, 32, 48}}, Box3{{5, 40, 0}, {9, 64, 3}}}) {
    EXPECT_EQ(trace_box(cam, box, 0.5, 1), brute_force(cam, box, 0.5));
  }
}

std::vector<Box3> split(const Box3& b, int axis, double at) {
  Box3 lo = b, hi = b;
  lo.hi[axis] = at;
  hi.lo[axis] = at;
  return {lo, hi};
}

// The box cut into nx × ny × nz cells at the given planes (inner planes only).
std::vector<Box3> grid_split(const Box3& b, const std::array<std::vector<double>, 3>& inner) {
  std::array<std::vector<double>, 3> planes;
  for (int a = 0; a < 3; ++a) {
    planes[a].push_back(b.lo[a]);
    planes[a].insert(planes[a].end(), inner[a].begin(), inner[a].end());
    planes[a].push_back(b.hi[a]);
  }
  std::vector<Box3> out;
  for (std::size_t k = 0; k + 1 < planes[2].size(); ++k) {
    for (std::size_t j = 0; j + 1 < planes[1].size(); ++j) {
      for (std::size_t i = 0; i + 1 < planes[0].size(); ++i) {
        out.push_back(
            {{planes[0][i], planes[1][j], planes[2][k]}, {planes[0][i + 1], planes[1][j + 1], planes[2][k + 1]}});
      }
    }
  }
  return out;
}

void expect_partition_adds_up(const Camera& cam, const Box3& whole, const std::vector<Box3>& parts, double step) {
  const RayStats all = trace_box(cam, whole, step, 1);
  ASSERT_GT(all.samples, 0);
  double samples = 0, rays = 0;
  for (const Box3& part : parts) {
    const RayStats s = trace_box(cam, part, step, 1);
    EXPECT_LE(s.rays, all.rays);
    samples += s.samples;
    rays += s.rays;
  }
  EXPECT_EQ(samples, all.samples);
  EXPECT_GE(rays, all.rays);  // every ray through the whole passes through at least one part
}

TEST_P(TraceBoxView, SamplesOfTwoHalvesAddUpExactlyToTheWhole) {
  const Camera cam = camera();
  const Box3 whole{{0, 0, 0}, {64, 64, 64}};
  for (int axis = 0; axis < 3; ++axis) {
    for (const double at : {32.0, 13.0}) {
      for (const double step : {1.0, 0.7}) {
        SCOPED_TRACE(testing::Message() << "axis " << axis << " at " << at << " step " << step);
        expect_partition_adds_up(cam, whole, split(whole, axis, at), step);
      }
    }
  }
}

TEST_P(TraceBoxView, SamplesOfEightOctantsAndOfAnUnevenGridAddUpExactlyToTheWhole) {
  const Camera cam = camera();
  const Box3 whole{{0, 0, 0}, {64, 64, 64}};
  for (const double step : {1.0, 0.37}) {
    SCOPED_TRACE(step);
    expect_partition_adds_up(cam, whole, grid_split(whole, {{{32}, {32}, {32}}}), step);
    expect_partition_adds_up(cam, whole, grid_split(whole, {{{8, 16, 40}, {32, 33}, {1, 60}}}), step);
  }
}

TEST_P(TraceBoxView, ANestedBoxNeverHasMoreRaysOrSamplesThanItsParent) {
  const Camera cam = camera();
  Box3 box{{0, 0, 0}, {64, 64, 64}};
  RayStats parent = trace_box(cam, box, 1.0, 1);
  for (int level = 0; level < 6; ++level) {
    const int axis = level % 3;
    box = split(box, axis, 0.5 * (box.lo[axis] + box.hi[axis]))[static_cast<std::size_t>(level % 2)];
    const RayStats child = trace_box(cam, box, 1.0, 1);
    EXPECT_LE(child.rays, parent.rays);
    EXPECT_LE(child.samples, parent.samples);
    parent = child;
  }
}

TEST_P(TraceBoxView, TraceBoxesGivesTraceBoxBitForBit) {
  const Camera cam = camera();
  std::vector<Box3> boxes = grid_split({{0, 0, 0}, {64, 64, 64}}, {{{8, 16, 40}, {32}, {1, 60}}});
  boxes.push_back({{-500, -500, -500}, {-400, -400, -400}});  // off screen or behind
  boxes.push_back({{0, 0, 0}, {0, 64, 64}});                  // zero thickness
  for (const int s : {1, 5}) {
    std::vector<RayStats> out(boxes.size());
    trace_boxes(cam, boxes, 0.8, s, out);
    for (std::size_t b = 0; b < boxes.size(); ++b) EXPECT_EQ(out[b], trace_box(cam, boxes[b], 0.8, s)) << b;
  }
}

INSTANTIATE_TEST_SUITE_P(Cameras, TraceBoxView, ::testing::ValuesIn(views()),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(TraceBox, SubsampledTracingConvergesToEveryPixel) {
  const Camera cam = make_camera({{-300, 30, 150}, {64, 64, 64}}, 30, 256, 256);
  const Box3 box{{0, 0, 0}, {128, 128, 128}};
  const RayStats exact = trace_box(cam, box, 1.0, 1);
  ASSERT_GT(exact.rays, 0.3 * 256 * 256);  // the box covers much of the screen, but not all of it
  ASSERT_LT(exact.rays, 0.95 * 256 * 256);
  for (const auto& [s, tolerance] : std::array<std::pair<int, double>, 3>{{{2, 0.01}, {4, 0.02}, {8, 0.04}}}) {
    const RayStats sub = trace_box(cam, box, 1.0, s);
    EXPECT_NEAR(sub.rays / exact.rays, 1.0, tolerance) << s;
    EXPECT_NEAR(sub.samples / exact.samples, 1.0, tolerance) << s;
  }
}

TEST(TraceBox, BlocksCoverEveryPixelOnceEvenWhenTheImageIsNotAMultipleOfTheSubsample) {
  // With the eye inside the box every ray hits, so the weights must add up to the pixel count.
  const Camera cam = make_camera({{5, 5, 5}, {6, 7, 8}}, 60, 203, 157);
  for (const int s : {1, 3, 4, 16, 300}) {
    EXPECT_EQ(trace_box(cam, cube10, 1.0, s).rays, 203.0 * 157.0) << s;
  }
}

TEST(TraceBox, SamplesFallOffAsTheSquareOfTheDistance) {
  // A 16³ box on the optical axis, seen from 400 and from 800 voxels: a quarter of the rays, the same chords.
  const Box3 box{{-8, -8, -8}, {8, 8, 8}};
  const auto samples_at = [&](double d) {
    return trace_box(make_camera({{d, 1, 2}, {0, 1, 2}}, 10, 512, 512), box, 0.5, 1).samples;
  };
  EXPECT_NEAR(samples_at(400) / samples_at(800), 4.0, 0.08);
  // Far field by hand: the pixels cover (pixel_scale·d)² each, so samples ≈ V / ((pixel_scale·d)² · step).
  const double scale = 2 * std::tan(5 * std::numbers::pi / 180) / 512;
  EXPECT_NEAR(samples_at(800) / (16.0 * 16 * 16 / (scale * 800 * scale * 800 * 0.5)), 1.0, 0.03);
}

TEST(TraceBox, ABoxBehindTheEyeOrOffScreenCostsNothing) {
  const Camera cam = make_camera({{0, 0, 0}, {1, 0, 0}}, 30, 64, 64);
  EXPECT_EQ(trace_box(cam, {{-20, -5, -5}, {-10, 5, 5}}, 1.0), RayStats{});
  EXPECT_EQ(trace_box(cam, {{10, 100, -5}, {20, 110, 5}}, 1.0), RayStats{});
}

TEST(TraceBox, RejectsABadStepSubsampleOrBox) {
  const Camera cam = make_camera({{-20, 5, 5}, {5, 5, 5}}, 30, 16, 16);
  EXPECT_THROW((void)trace_box(cam, cube10, 0.0), std::invalid_argument);
  EXPECT_THROW((void)trace_box(cam, cube10, NAN), std::invalid_argument);
  EXPECT_THROW((void)trace_box(cam, cube10, 1.0, 0), std::invalid_argument);
  EXPECT_THROW((void)trace_box(cam, {{0, 5, 0}, {1, 4, 1}}, 1.0), std::invalid_argument);
  EXPECT_THROW((void)estimate_box(cam, cube10, -1.0), std::invalid_argument);
  std::vector<RayStats> out(1);
  const std::vector<Box3> two{cube10, cube10};
  EXPECT_THROW(trace_boxes(cam, two, 1.0, 1, out), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------------------------
// screen_footprint

struct HitBounds {
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = INT32_MIN, y1 = INT32_MIN;
  int hits = 0;
};

HitBounds hit_pixels(const Camera& cam, const Box3& box, const ScreenRect& rect, int& outside) {
  HitBounds b;
  outside = 0;
  for (int py = 0; py < cam.height; ++py) {
    for (int px = 0; px < cam.width; ++px) {
      double t0 = 0, t1 = 0;
      if (!intersect_ray_box(cam.eye, cam.ray_dir(px, py), box, t0, t1)) continue;
      ++b.hits;
      b.x0 = std::min(b.x0, px);
      b.y0 = std::min(b.y0, py);
      b.x1 = std::max(b.x1, px + 1);
      b.y1 = std::max(b.y1, py + 1);
      outside += px < rect.x0 || px >= rect.x1 || py < rect.y0 || py >= rect.y1;
    }
  }
  return b;
}

TEST(ScreenFootprint, ContainsEveryPixelWhoseRayHitsABoxInFrontAndIsTight) {
  const Camera cam = make_camera({{-60, 10, 20}, {32, 30, 30}}, 45, 120, 90);
  for (const Box3& box : {Box3{{0, 0, 0}, {64, 64, 64}}, Box3{{10, 20, 5}, {14, 60, 9}}, Box3{{0, -10, 0}, {5, 0, 50}},
                          Box3{{-59, 9.5, 19.5}, {-58, 10.5, 20.5}}}) {
    const ScreenRect rect = screen_footprint(cam, box);
    int outside = 0;
    const HitBounds hits = hit_pixels(cam, box, rect, outside);
    ASSERT_GT(hits.hits, 0);
    EXPECT_EQ(outside, 0);
    // Tight: the rectangle is the hit pixels' bounding box, give or take the outward rounding.
    EXPECT_LE(hits.x0 - rect.x0, 1);
    EXPECT_LE(rect.x1 - hits.x1, 1);
    EXPECT_LE(hits.y0 - rect.y0, 1);
    EXPECT_LE(rect.y1 - hits.y1, 1);
  }
}

TEST(ScreenFootprint, ClipsABoxReachingBehindTheEyeWithoutLosingAPixel) {
  // Eye just outside a long slab that extends behind it; boxes beside the eye; a box containing the eye.
  const Camera cam = make_camera({{0, 0, 0}, {10, 3, 1}}, 50, 80, 60);
  for (const Box3& box :
       {Box3{{-50, 2, -5}, {50, 8, 5}}, Box3{{-50, -20, -20}, {30, -1, 20}}, Box3{{-5, -5, 1}, {5, 5, 3}},
        Box3{{-1, -1, -1}, {1, 1, 1}}, Box3{{-30, 0, 0}, {0.5, 5, 5}}}) {
    const ScreenRect rect = screen_footprint(cam, box);
    int outside = 0;
    const HitBounds hits = hit_pixels(cam, box, rect, outside);
    EXPECT_GT(hits.hits, 0);
    EXPECT_EQ(outside, 0);
    EXPECT_GE(rect.x0, 0);
    EXPECT_GE(rect.y0, 0);
    EXPECT_LE(rect.x1, cam.width);
    EXPECT_LE(rect.y1, cam.height);
  }
  // A box containing the eye covers the image; one wholly behind covers nothing.
  EXPECT_EQ(screen_footprint(cam, {{-1, -1, -1}, {1, 1, 1}}), (ScreenRect{0, 0, 80, 60}));
  EXPECT_EQ(screen_footprint(cam, {{-30, -5, -5}, {-10, 5, 5}}), ScreenRect{});
}

// ---------------------------------------------------------------------------------------------------------------
// estimate_box

TEST(EstimateBox, AgreesWithTracingForBoxesFarFromTheEye) {
  const Camera cam = make_camera({{-900, 200, 300}, {512, 512, 512}}, 30, 1024, 1024);
  // Cubes, a flat and a long box, 10–25 times their size away, centred on and off the optical axis (the image
  // edges are at tan 15° ≈ 0.27).
  struct Case {
    double depth, right, up;
    Vec3 size;
  };
  for (const Case& c :
       {Case{1000, 0, 0, {64, 64, 64}}, Case{1500, 0.2, -0.15, {64, 64, 64}}, Case{800, -0.2, 0.2, {32, 32, 32}},
        Case{1200, 0.1, 0.1, {128, 128, 16}}, Case{1200, -0.1, -0.2, {32, 128, 32}}}) {
    const Vec3 centre = cam.eye + (cam.forward + cam.right * c.right + cam.up * c.up) * c.depth;
    const Box3 box{centre - c.size * 0.5, centre + c.size * 0.5};
    const RayStats traced = trace_box(cam, box, 1.0, 1);
    const RayStats estimated = estimate_box(cam, box, 1.0);
    ASSERT_GT(traced.rays, 500);
    EXPECT_NEAR(estimated.rays / traced.rays, 1.0, 0.03);
    EXPECT_NEAR(estimated.samples / traced.samples, 1.0, 0.03);
  }
}

TEST(EstimateBox, CostsNothingOffScreenAndFallsBackToTracingAroundTheEye) {
  const Camera cam = make_camera({{5, 5, 5}, {20, 5, 5}}, 30, 128, 96);
  EXPECT_EQ(estimate_box(cam, {{5, 200, 5}, {10, 210, 10}}, 1.0), RayStats{});
  const RayStats inside = estimate_box(cam, cube10, 1.0);
  EXPECT_EQ(inside.rays, 128.0 * 96.0);
  EXPECT_GT(inside.samples, 5.0 * 128 * 96);  // every ray runs at least 5 voxels inside
}

}  // namespace
}  // namespace brickyard
