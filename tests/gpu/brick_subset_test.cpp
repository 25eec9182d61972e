// A renderer that holds only some bricks (one device of brickyard render): bricks generated alone equal the bricks of
// the generated volume, and rendering with them, or with several threads, gives the whole-volume renderer's pixels;
// a whole frame is the same image on any thread count.
#include <gtest/gtest.h>

#include <vector>

#include "core/camera.hpp"
#include "gpu/cpu_raycaster.hpp"
#include "gpu/volume.hpp"

namespace brickyard::gpu {
namespace {

constexpr Extent3 kVolume{40, 36, 30};

class BrickAlone : public ::testing::TestWithParam<VoxelType> {};

TEST_P(BrickAlone, AGeneratedBrickHoldsTheValuesExtractedFromTheGeneratedVolume) {
  const ProceduralSpec spec{ProceduralKind::shells, 5};
  const HostVolume v = generate_volume(spec, kVolume, GetParam());
  const BrickGrid grid(kVolume, 16);
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    const VoxelBox box = grid.voxels(BrickId(b));
    // Independent computation: the whole volume generated, then the brick cut out of it.
    const BrickVoxels want = extract_brick(v, box);
    const BrickVoxels got = generate_brick(spec, kVolume, GetParam(), box);
    ASSERT_EQ(got.values.size(), want.values.size());
    for (std::size_t i = 0; i < want.values.size(); ++i) ASSERT_EQ(got.values[i], want.values[i]) << b << " " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Types, BrickAlone, ::testing::Values(VoxelType::uint8, VoxelType::uint16, VoxelType::float32));

RenderSettings settings() {
  RenderSettings s;
  s.step = 0.8;
  s.tf = make_transfer_function("ct", s.step);
  return s;
}

bool same_pixels(const SubImage& a, const SubImage& b) {
  if (!(a.rect == b.rect) || a.pixels.size() != b.pixels.size()) return false;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    if (a.pixels[i].r != b.pixels[i].r || a.pixels[i].g != b.pixels[i].g || a.pixels[i].b != b.pixels[i].b ||
        a.pixels[i].a != b.pixels[i].a) {
      return false;
    }
  }
  return true;
}

TEST(BrickSubset, ARendererOfSomeBricksRendersThemAsTheWholeVolumeRendererAndRefusesTheOthers) {
  const ProceduralSpec spec{ProceduralKind::shells, 2};
  const BrickGrid grid(kVolume, 16);
  const CpuRaycaster whole(generate_volume(spec, kVolume, VoxelType::uint16), grid);
  const std::vector<BrickId> held{BrickId(1), BrickId(4), BrickId(6)};
  CpuRaycaster some(grid, spec, VoxelType::uint16, held);
  const Camera cam = make_camera({{-30, 70, 60}, {20, 18, 15}}, 40.0, 48, 40);
  const std::vector<JobSpec> jobs = brick_jobs(grid);
  std::int64_t pixels = 0;
  for (const BrickId b : held) {
    const SubImage want = whole.render_job(cam, jobs[b.index()], settings(), Precision::single);
    pixels += want.rect.pixels();
    EXPECT_TRUE(same_pixels(some.render_job(cam, jobs[b.index()], settings(), Precision::single), want)) << b.value();
    some.set_threads(3);
    EXPECT_TRUE(same_pixels(some.render_job(cam, jobs[b.index()], settings(), Precision::single), want)) << b.value();
    some.set_threads(1);
  }
  EXPECT_GT(pixels, 100) << "the view must show the held bricks";
  EXPECT_THROW((void)some.render_job(cam, jobs[0], settings(), Precision::single), std::invalid_argument);
  // Independent computation: the ghosted extents of the three bricks, 4 bytes (a float) per voxel.
  std::int64_t want_bytes = 0;
  for (const BrickId b : held) want_bytes += grid.device_bytes(b, 4);
  EXPECT_EQ(some.brick_bytes(), want_bytes);
  EXPECT_THROW(some.set_threads(0), std::invalid_argument);
}

TEST(CpuFrame, IsTheSameImageOnOneAndOnThreeThreadsAndReportsEveryJobOnce) {
  const BrickGrid grid(kVolume, 16);
  CpuRaycaster rc(generate_volume({ProceduralKind::shells, 2}, kVolume, VoxelType::uint16), grid);
  const Camera cam = make_camera({{-30, 70, 60}, {20, 18, 15}}, 40.0, 48, 40);
  const std::vector<JobSpec> jobs = brick_jobs(grid);
  const auto frame = [&](int threads) {
    rc.set_threads(threads);
    std::vector<int> reported(jobs.size(), 0);
    std::size_t last_done = 0;
    CpuRaycaster::FrameOptions options;
    options.job_done = [&](std::size_t job, std::size_t done) {
      ++reported[job];
      EXPECT_EQ(done, last_done + 1);
      last_done = done;
    };
    Image image = rc.render_frame(cam, jobs, settings(), Precision::single, options);
    EXPECT_EQ(reported, std::vector<int>(jobs.size(), 1)) << threads << " threads";
    return image;
  };
  const Image one = frame(1);
  const Image three = frame(3);
  ASSERT_EQ(one.pixels.size(), three.pixels.size());
  double mass = 0;
  for (std::size_t i = 0; i < one.pixels.size(); ++i) {
    const Pixel &a = one.pixels[i], &b = three.pixels[i];
    EXPECT_TRUE(a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a) << "pixel " << i;
    mass += a.a;
  }
  EXPECT_GT(mass, 20.0) << "the view must show the volume";
}

}  // namespace
}  // namespace brickyard::gpu
