// Numerical hard cases of the CPU side of gpu/: compositing thousands of layers, whose transmittance underflows,
// and sample counts of cameras exactly on brick planes, edges and corners.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/camera.hpp"
#include "core/cost_model.hpp"
#include "gpu/cpu_raycaster.hpp"
#include "gpu/image.hpp"

namespace brickyard::gpu {
namespace {

TEST(HardCases, CompositingFiveThousandLayersWhoseTransmittanceUnderflowsStaysFiniteAndBelowFullOpacity) {
  // Front to back, layer k of opacity a_k under what is there: the remaining transmittance is Π(1 − a_k). With
  // 5000 layers of 0.02 it is 0.98^5000 = 1.7e-44, below float's smallest normal (1.2e-38), and the layers of 0.9
  // in between drive it to exactly 0. The result must stay finite, opacity in [0, 1], colour ≤ opacity
  // (premultiplied), and equal a double-precision composite within float rounding (independent computation).
  const int layers = 5000;
  std::vector<SubImage> subs;
  std::vector<std::size_t> order;
  double r = 0, a = 0;
  for (int k = 0; k < layers; ++k) {
    const float alpha = k % 1000 == 999 ? 0.9f : 0.02f;
    const float red = 0.5f * alpha;
    subs.push_back(SubImage{ScreenRect{0, 0, 2, 1}, {Pixel{red, 0, 0, alpha}, Pixel{0, 0, red, alpha}}});
    order.push_back(static_cast<std::size_t>(k));
    r += (1 - a) * red;
    a += (1 - a) * alpha;
  }
  const Image img = composite(2, 1, subs, order);
  for (const Pixel& p : img.pixels) {
    EXPECT_TRUE(std::isfinite(p.r) && std::isfinite(p.g) && std::isfinite(p.b) && std::isfinite(p.a));
    EXPECT_GE(p.a, 0.0f);
    EXPECT_LE(p.a, 1.0f);
    EXPECT_LE(p.r + p.g + p.b, p.a);
  }
  EXPECT_NEAR(img.pixels[0].r, r, 1e-5);
  EXPECT_NEAR(img.pixels[0].a, a, 1e-6);
  EXPECT_NEAR(img.pixels[1].b, r, 1e-5);
  // Nearly transparent layers: 4000 of opacity 1e-6 leave 0.996 of the light (1 − (1 − 1e-6)^4000 = 0.004).
  subs.clear();
  order.clear();
  for (int k = 0; k < 4000; ++k) {
    subs.push_back(SubImage{ScreenRect{0, 0, 1, 1}, {Pixel{0, 1e-6f, 0, 1e-6f}}});
    order.push_back(static_cast<std::size_t>(k));
  }
  const Image faint = composite(1, 1, subs, order);
  EXPECT_NEAR(faint.pixels[0].a, 1 - std::pow(1 - 1e-6, 4000), 1e-5);  // 0.003992, not 0
}

TEST(HardCases, CamerasOnBrickPlanesEdgesAndCornersCountTheSameSamplesBrickedAsWhole) {
  // The CPU raycaster's own sample count (the GPU's single precision) over the 8 bricks of 32³ adds up to its count
  // over the whole 64³ box within a few samples, for cameras whose rays lie exactly in brick planes (zero direction
  // components), run along an edge where two planes meet or through the corner where all eight bricks meet; it is
  // never negative. Where two boxes disagree about a sample exactly on their shared face in float, one sample per
  // ray crossing a face may be counted twice or not at all: the bound allows one per crossing ray.
  const HostVolume v = generate_volume({ProceduralKind::shells, 3}, {64, 64, 64}, VoxelType::uint8);
  const BrickGrid whole_grid({64, 64, 64}, 64), grid({64, 64, 64}, 32);
  const CpuRaycaster whole(v, whole_grid), bricked(v, grid);
  const CameraPose poses[] = {
      {{32, -40, 20}, {32, 10, 20}},    // on the plane x = 32, along +y
      {{32, -40, 32}, {32, 10, 32}},    // on the edge x = z = 32, along +y
      {{-20, -20, -20}, {32, 32, 32}},  // the centre ray through the corner of all eight bricks
      {{32, 32, 32}, {60, 32, 32}},     // the eye on that corner, along +x
      {{0, 20, -30}, {0, 20, 10}},      // on the volume's face x = 0, along +z
  };
  for (const CameraPose& pose : poses) {
    const Camera cam = make_camera(pose, 40.0, 33, 33);
    const std::int64_t all = whole.count_samples(cam, brick_jobs(whole_grid)[0], 1.0);
    std::int64_t sum = 0;
    for (const JobSpec& j : brick_jobs(grid)) {
      const std::int64_t n = bricked.count_samples(cam, j, 1.0);
      EXPECT_GE(n, 0);
      sum += n;
    }
    EXPECT_GT(all, 0) << pose.eye.x << "," << pose.eye.y << "," << pose.eye.z;
    EXPECT_LE(std::abs(sum - all), 33 * 33) << pose.eye.x << "," << pose.eye.y << "," << pose.eye.z;
  }
}

}  // namespace
}  // namespace brickyard::gpu
