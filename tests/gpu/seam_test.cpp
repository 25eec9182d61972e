// The seam test: bricked (and split) rendering, composited in visibility order, equals the single-box render.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/camera.hpp"
#include "core/job_tree.hpp"
#include "gpu/cpu_raycaster.hpp"

namespace brickyard::gpu {
namespace {

constexpr std::int64_t kN = 48;

struct SeamCase {
  std::string name;
  CameraPose pose;
  std::int64_t brick_size;
};

const HostVolume& volume() {
  static const HostVolume v = generate_volume({ProceduralKind::shells, 3}, {kN, kN, kN}, VoxelType::uint16);
  return v;
}

RenderSettings settings() {
  RenderSettings s;
  s.step = 0.75;
  s.tf = make_transfer_function("ct", s.step);
  return s;
}

double max_difference(const Image& a, const Image& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    m = std::max({m, std::abs(double{a.pixels[i].r} - b.pixels[i].r), std::abs(double{a.pixels[i].g} - b.pixels[i].g),
                  std::abs(double{a.pixels[i].b} - b.pixels[i].b), std::abs(double{a.pixels[i].a} - b.pixels[i].a)});
  }
  return m;
}

double total_opacity(const Image& a) {
  double s = 0;
  for (const Pixel& p : a.pixels) s += p.a;
  return s;
}

class Seam : public ::testing::TestWithParam<SeamCase> {};

TEST_P(Seam, BrickedAndCompositedImageEqualsTheSingleBoxRender) {
  const SeamCase& c = GetParam();
  // 41 × 41 pixels: the centre pixel's ray goes exactly through the focus, so with the focus on a brick plane the
  // middle row and column of rays lie in brick planes, with zero direction components for axis-aligned views.
  const Camera cam = make_camera(c.pose, 50.0, 41, 41);
  const BrickGrid whole_grid({kN, kN, kN}, kN);
  const CpuRaycaster whole(volume(), whole_grid);
  const Image reference = whole.render_frame(cam, brick_jobs(whole_grid), settings(), Precision::double_);
  ASSERT_GT(total_opacity(reference), 20.0) << "the view must see the volume for the test to mean anything";

  const BrickGrid grid({kN, kN, kN}, c.brick_size);
  const CpuRaycaster bricked(volume(), grid);
  const Image image = bricked.render_frame(cam, brick_jobs(grid), settings(), Precision::double_);
  EXPECT_LE(max_difference(image, reference), 1e-5);

  // Split jobs too: every brick halved twice along axes chosen by the view, then once more along x.
  std::vector<JobSpec> jobs;
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    std::vector<JobBox> boxes{JobBox{BrickId(b), {0, 0, 0}, {0, 0, 0}}};
    for (int level = 0; level < 3; ++level) {
      std::vector<JobBox> next;
      for (const JobBox& j : boxes) {
        const int axis = level < 2 ? split_axis(job_voxels(grid, j), cam.forward) : 0;
        for (const JobBox& child : split_job(j, axis)) next.push_back(child);
      }
      boxes = next;
    }
    for (const JobBox& j : boxes) jobs.push_back({BrickId(b), job_voxels(grid, j)});
  }
  const Image split = bricked.render_frame(cam, jobs, settings(), Precision::double_);
  EXPECT_LE(max_difference(split, reference), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(
    Cameras, Seam,
    ::testing::Values(SeamCase{"EyeAndFocusOnBrickPlanesLookingAlongY", {{16, -40, 32}, {16, 24, 32}}, 16},
                      SeamCase{"AxisAlignedAlongZ", {{24, 24, -60}, {24, 24, 24}}, 16},
                      SeamCase{"AxisAlignedAlongMinusXOnPlanes", {{110, 32, 16}, {20, 32, 16}}, 16},
                      SeamCase{"GrazingTheTopFace", {{-30, 24, 48.02}, {60, 24, 47.5}}, 16},
                      SeamCase{"EyeOnTheTopFacePlane", {{24, -50, 48}, {24, 40, 40}}, 16},
                      SeamCase{"CornerDiagonal", {{-25, -25, -25}, {24, 24, 24}}, 16},
                      SeamCase{"JustOutsideAVolumeCorner", {{48, 48, 48.001}, {20, 10, 30}}, 16},
                      SeamCase{"EyeOnAVolumeCorner", {{48, 48, 48}, {20, 10, 30}}, 16},
                      SeamCase{"EyeOnTheOrigin", {{0, 0, 0}, {30, 24, 20}}, 16},
                      SeamCase{"EyeInsideOnAnInnerBrickCorner", {{16, 16, 16}, {40, 30, 20}}, 16},
                      SeamCase{"EyeInsideOnTheCentralBrickCorner", {{32, 32, 32}, {5, 40, 12}}, 16},
                      SeamCase{"PartialEdgeBricks", {{90, -35, 70}, {20, 30, 22}}, 20},
                      SeamCase{"ObliqueOddBricks", {{-40, 70, 20}, {30, 20, 25}}, 13}),
    [](const auto& p) { return p.param.name; });

TEST(SeamSingle, SinglePrecisionBrickedRenderStaysWithinRoundingOfTheReference) {
  // Float positions are rounded differently in brick-local and whole-volume coordinates; the difference stays at
  // the level of float rounding of the sampled values.
  const Camera cam = make_camera({{90, -35, 70}, {20, 30, 22}}, 50.0, 41, 41);
  const BrickGrid whole_grid({kN, kN, kN}, kN);
  const BrickGrid grid({kN, kN, kN}, 16);
  const Image a =
      CpuRaycaster(volume(), whole_grid).render_frame(cam, brick_jobs(whole_grid), settings(), Precision::single);
  const Image b = CpuRaycaster(volume(), grid).render_frame(cam, brick_jobs(grid), settings(), Precision::single);
  // 3.9e-7 measured (Debian 12, GCC 12, x86-64); 1e-5 leaves room for another compiler's libm and stays far below
  // what a seam or compositing error costs (the bricks blended in reverse order: about 1e-2).
  EXPECT_LE(max_difference(a, b), 1e-5) << "measured " << max_difference(a, b);
}

}  // namespace
}  // namespace brickyard::gpu
