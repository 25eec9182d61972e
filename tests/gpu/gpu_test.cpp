// Tests that need a CUDA device; each skips with the reason where there is none.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/camera.hpp"
#include "core/job_tree.hpp"
#include "gpu/cpu_raycaster.hpp"
#include "gpu/device_info.hpp"
#include "gpu/image.hpp"
#include "gpu/raycaster.hpp"
#include "gpu/trace_capture.hpp"

namespace brickyard::gpu {
namespace {

#define REQUIRE_GPU()                                                                     \
  do {                                                                                    \
    const DeviceInfo dev = query_device();                                                \
    if (!dev.available) GTEST_SKIP() << "no CUDA device (" << dev.why_unavailable << ")"; \
  } while (0)

constexpr Extent3 kVolume{40, 36, 44};

const HostVolume& volume() {
  static const HostVolume v = generate_volume({ProceduralKind::shells, 2}, kVolume, VoxelType::uint16);
  return v;
}

RenderSettings settings() {
  RenderSettings s;
  s.step = 0.8;
  s.tf = make_transfer_function("ct", s.step);
  return s;
}

const std::vector<CameraPose>& poses() {
  static const std::vector<CameraPose> p{{{-40, 15, 60}, {20, 18, 22}},
                                         {{20, 18, -50}, {20, 18, 22}},
                                         {{85, 70, 10}, {18, 20, 25}},
                                         {{40, 36, 44.5}, {10, 5, 20}}};
  return p;
}

// Every sub-image of `got` equals `want`'s bit for bit.
void expect_same_pixels(const std::vector<SubImage>& got, const std::vector<SubImage>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t j = 0; j < want.size(); ++j) {
    ASSERT_EQ(got[j].rect, want[j].rect) << what << " job " << j;
    for (std::size_t i = 0; i < want[j].pixels.size(); ++i) {
      const Pixel& a = got[j].pixels[i];
      const Pixel& b = want[j].pixels[i];
      ASSERT_TRUE(a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a) << what << " job " << j << " pixel " << i;
    }
  }
}

// Early ray termination at opacity 0.2: the scene's pixels reach at most about 0.45, so at 0.9 no ray would stop.
// Renders `jobs` with and without it and checks that it stops some rays, so the tests below compare stopped rays.
RenderSettings stopping_settings(Raycaster& rc, const Camera& cam, const std::vector<JobSpec>& jobs) {
  RenderSettings s = settings();
  rc.set_settings(s);
  const std::vector<SubImage> full = rc.render_jobs(cam, jobs);
  s.ert_opacity = 0.2;
  rc.set_settings(s);
  const std::vector<SubImage> stopped = rc.render_jobs(cam, jobs);
  std::size_t changed = 0;
  for (std::size_t j = 0; j < full.size(); ++j) {
    for (std::size_t i = 0; i < full[j].pixels.size(); ++i) changed += full[j].pixels[i].a != stopped[j].pixels[i].a;
  }
  EXPECT_GT(changed, 0u) << "early ray termination stopped no ray";
  return s;
}

class GpuVoxels : public ::testing::TestWithParam<VoxelType> {};

TEST_P(GpuVoxels, TheGpuGeneratorGivesTheCpuGeneratorsBricksBitForBit) {
  REQUIRE_GPU();
  const BrickGrid grid(kVolume, 16);
  for (const ProceduralKind kind : {ProceduralKind::shells, ProceduralKind::marschner_lobb}) {
    const HostVolume v = generate_volume({kind, 7}, kVolume, GetParam());
    const Raycaster rc(grid, ProceduralSpec{kind, 7}, GetParam());
    for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
      ASSERT_EQ(rc.download_brick(BrickId(b)), extract_brick_bytes(v, grid.voxels(BrickId(b))))
          << "brick " << b << " of " << to_string(kind);
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Types, GpuVoxels, ::testing::Values(VoxelType::uint8, VoxelType::uint16, VoxelType::float32),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST(Gpu, ImagesMatchTheCpuReferenceWithinTheBoundOfEightBitTextureWeights) {
  REQUIRE_GPU();
  const BrickGrid grid(kVolume, 16);
  Raycaster rc(grid, volume());
  rc.set_settings(settings());
  const CpuRaycaster cpu(volume(), grid);
  double worst_ratio = 0, worst_error = 0, seen = 0;
  std::int64_t violations = 0, values = 0;
  for (const CameraPose& pose : poses()) {
    const Camera cam = make_camera(pose, 45.0, 48, 40);
    const std::vector<JobSpec> jobs = brick_jobs(grid);
    const std::vector<SubImage> gpu_subs = rc.render_jobs(cam, jobs);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      std::vector<float> bound;
      const SubImage want = cpu.render_job(cam, jobs[j], settings(), Precision::single, &bound);
      ASSERT_EQ(gpu_subs[j].rect, want.rect);
      for (std::size_t i = 0; i < want.pixels.size(); ++i) {
        const Pixel& g = gpu_subs[j].pixels[i];
        const Pixel& c = want.pixels[i];
        for (const double e : {std::abs(double{g.r} - c.r), std::abs(double{g.g} - c.g), std::abs(double{g.b} - c.b),
                               std::abs(double{g.a} - c.a)}) {
          violations += e > bound[i] ? 1 : 0;
          ++values;
          worst_error = std::max(worst_error, e);
          worst_ratio = std::max(worst_ratio, e / bound[i]);
        }
        seen += c.a;
      }
    }
  }
  EXPECT_GT(seen, 50.0);
  RecordProperty("worst_abs_error", std::to_string(worst_error));
  RecordProperty("worst_error_over_bound", std::to_string(worst_ratio));
  std::printf("GPU vs CPU: worst absolute error %.3g, worst error / bound %.3f, %lld of %lld values over the bound\n",
              worst_error, worst_ratio, static_cast<long long>(violations), static_cast<long long>(values));
  EXPECT_EQ(violations, 0);
}

TEST(Gpu, EveryKernelShapeAndUnrollRendersTheSamePixelsBitForBit) {
  REQUIRE_GPU();
  // A pixel's ray does not depend on which thread computes it: only the mapping of threads to pixels changes.
  const BrickGrid grid(kVolume, 16);
  Raycaster rc(grid, volume());
  const std::vector<JobSpec> jobs = brick_jobs(grid);
  for (const CameraPose& pose : poses()) {
    const Camera cam = make_camera(pose, 45.0, 53, 37);  // not a multiple of any block edge
    rc.set_kernel_shape(kKernelShapes[0]);
    rc.set_unroll(1);
    stopping_settings(rc, cam, jobs);  // the unrolled loop's early exit too
    const std::vector<SubImage> want = rc.render_jobs(cam, jobs);
    for (const KernelShape& shape : kKernelShapes) {
      for (const int unroll : {1, 2, 4, 8}) {
        rc.set_kernel_shape(shape);
        rc.set_unroll(unroll);
        expect_same_pixels(rc.render_jobs(cam, jobs), want, to_string(shape) + " unroll " + std::to_string(unroll));
      }
    }
  }
}

TEST(Gpu, EveryRayOrderRendersTheSamePixelsBitForBit) {
  REQUIRE_GPU();
  // Synchronised tiles, lines and plane-synchronised or plane-tracking lines change which rays a warp marches together
  // and when a lane takes a sample, never a ray's samples or their order: the pixels must equal the tiles' bit for bit,
  // rays stopped early included, and so must the fetch-only kernels' sums (the speed benchmark's reference). Bricks of
  // 16 (short rays, many partial warps) and the whole volume as one brick (long rays).
  for (const int brick : {16, 64}) {
    const BrickGrid grid(kVolume, brick);
    Raycaster rc(grid, volume());
    const std::vector<JobSpec> jobs = brick_jobs(grid);
    for (const CameraPose& pose : poses()) {
      const Camera cam = make_camera(pose, 45.0, 53, 37);
      rc.set_ray_order({});
      rc.set_unroll(4);
      stopping_settings(rc, cam, jobs);
      const std::vector<SubImage> want = rc.render_jobs(cam, jobs);
      const std::vector<SubImage> want_fetch = rc.render_jobs(cam, jobs, KernelMode::fetch_only);
      // `order` at every unroll, in the shape set on rc (`shape` names it, or is empty), against the tiles.
      const auto expect_order_matches = [&](const RayOrder& order, const std::string& shape) {
        rc.set_ray_order(order);
        for (const int unroll : {1, 4, 8}) {
          rc.set_unroll(unroll);
          std::string what = to_string(order);  // appended, not `+`: GCC 12 misreads " " + s (-Wrestrict)
          if (!shape.empty()) what.append(" ").append(shape);
          what.append(" unroll ").append(std::to_string(unroll)).append(" brick ").append(std::to_string(brick));
          expect_same_pixels(rc.render_jobs(cam, jobs), want, what);
          expect_same_pixels(rc.render_jobs(cam, jobs, KernelMode::fetch_only), want_fetch, what + " fetch-only");
        }
      };
      // Synchronised tiles in the default shape and in shapes whose warps are a row of 32 pixels and a Morton
      // square; the lines in their own layout.
      for (const KernelShape shape : {kKernelShapes[0], KernelShape{32, 8, false}, KernelShape{8, 8, true}}) {
        rc.set_kernel_shape(shape);
        for (int sync = 0; sync < 3; ++sync) expect_order_matches({-1, sync}, to_string(shape));
      }
      rc.set_kernel_shape(kKernelShapes[0]);
      for (int line = 0; line <= kAutoLine; ++line) {
        for (int sync = -1; sync < (line == kAutoLine ? 0 : 3); ++sync) {
          for (const bool track : {false, true}) {
            if (sync == line || (track && sync < 0 && line != kAutoLine)) continue;
            expect_order_matches({line, sync, track}, "");
          }
        }
      }
    }
  }
}

TEST(Gpu, ABadRayOrderIsRefusedByTheRaycaster) {
  REQUIRE_GPU();
  Raycaster rc(BrickGrid(kVolume, 16), volume());
  EXPECT_THROW(rc.set_ray_order({-1, 0, true}), std::invalid_argument);  // check_ray_order's cases: kernel_shape_test
  EXPECT_NO_THROW(rc.set_ray_order({kAutoLine, -1}));
}

TEST(Gpu, AShapeThatIsNotCompiledIsRefused) {
  REQUIRE_GPU();
  Raycaster rc(BrickGrid(kVolume, 16), volume());
  EXPECT_THROW(rc.set_kernel_shape({7, 7, false}), std::invalid_argument);
  EXPECT_THROW(rc.set_kernel_shape({16, 8, true}), std::invalid_argument);  // 16x8 is compiled, not in Morton order
  EXPECT_NO_THROW(rc.set_kernel_shape({16, 8, false}));
}

TEST(Gpu, TheCompositedFrameMatchesTheCpuFrame) {
  REQUIRE_GPU();
  const BrickGrid grid(kVolume, 12);
  Raycaster rc(grid, volume());
  rc.set_settings(settings());
  const CpuRaycaster cpu(volume(), grid);
  const Camera cam = make_camera(poses()[2], 45.0, 50, 50);
  const Image g = rc.render_frame(cam, brick_jobs(grid));
  const Image c = cpu.render_frame(cam, brick_jobs(grid), settings(), Precision::single);
  double err = 0, mass = 0;
  for (std::size_t i = 0; i < c.pixels.size(); ++i) {
    err = std::max(err, std::abs(double{g.pixels[i].a} - c.pixels[i].a));
    mass += c.pixels[i].a;
  }
  EXPECT_GT(mass, 50.0);
  std::printf("composited frame: worst opacity difference GPU vs CPU %.3g\n", err);
  EXPECT_LT(err, 0.02);  // per-job bounds summed over the bricks a ray crosses stay far below this
}

TEST(Gpu, TheGpuCompositorBlendsInVisibilityOrderAsTheCpuCompositorDoes) {
  REQUIRE_GPU();
  // The GPU's composited frame is the CPU compositor's blend of the GPU's own sub-images, bit for bit: the same
  // kernels render them (deterministic), and blend_under is the same IEEE float operations on both sides
  // (-fmad=false). The test above compares opacity only, which no order and no channel swap changes; this one sees
  // every channel, and the view is one where the order matters.
  const BrickGrid grid(kVolume, 12);
  Raycaster rc(grid, volume());
  rc.set_settings(settings());
  const Camera cam = make_camera(poses()[2], 45.0, 50, 50);
  const std::vector<JobSpec> jobs = brick_jobs(grid);
  const Image g = rc.render_frame(cam, jobs);
  const std::vector<SubImage> subs = rc.render_jobs(cam, jobs);
  std::vector<VoxelBox> boxes;
  for (const JobSpec& j : jobs) boxes.push_back(j.box);
  std::vector<std::size_t> order = visibility_order(boxes, cam.eye);
  const Image want = composite(cam.width, cam.height, subs, order);
  ASSERT_EQ(g.pixels.size(), want.pixels.size());
  for (std::size_t i = 0; i < want.pixels.size(); ++i) {
    const Pixel& a = g.pixels[i];
    const Pixel& b = want.pixels[i];
    ASSERT_TRUE(a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a) << "pixel " << i;
  }
  std::reverse(order.begin(), order.end());
  const Image reversed = composite(cam.width, cam.height, subs, order);
  double moved = 0;
  for (std::size_t i = 0; i < want.pixels.size(); ++i)
    moved = std::max(moved, std::abs(double{reversed.pixels[i].r} - want.pixels[i].r));
  EXPECT_GT(moved, 1e-3) << "the view must be one where the compositing order shows";
}

TEST(Gpu, TheSamplesOfASplitJobsChildrenSumToTheParentsAndMatchTheCpuCount) {
  REQUIRE_GPU();
  const BrickGrid grid(kVolume, 20);
  Raycaster rc(grid, volume());
  const CpuRaycaster cpu(volume(), grid);
  for (const CameraPose& pose : poses()) {
    const Camera cam = make_camera(pose, 45.0, 64, 48);
    for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
      const JobBox root{BrickId(b), {0, 0, 0}, {0, 0, 0}};
      std::vector<JobSpec> jobs{{BrickId(b), job_voxels(grid, root)}};
      for (int axis = 0; axis < 3; ++axis) {
        for (const JobBox& c : split_job(root, axis)) jobs.push_back({BrickId(b), job_voxels(grid, c)});
      }
      const std::vector<std::int64_t> n = rc.count_samples(cam, jobs);
      for (int axis = 0; axis < 3; ++axis) {
        EXPECT_EQ(n[1 + 2 * axis] + n[2 + 2 * axis], n[0]) << "brick " << b << " axis " << axis;
      }
      for (std::size_t j = 0; j < jobs.size(); ++j) EXPECT_EQ(n[j], cpu.count_samples(cam, jobs[j], 1.0));
    }
  }
}

TEST(Gpu, EveryTimingIsFiniteAndPositive) {
  REQUIRE_GPU();
  const BrickGrid grid(kVolume, 16);
  Raycaster rc(grid, ProceduralSpec{ProceduralKind::shells, 1}, VoxelType::uint16);
  CaptureParams p;
  p.header.volume = kVolume;
  p.header.brick_size = 16;
  p.header.image_width = 64;
  p.header.image_height = 64;
  p.header.fov_y_deg = 40;
  p.header.step = 1.0;
  p.header.camera.frames = 4;
  p.header.max_depth = 2;
  p.header.limits.max_depth = 2;
  p.warmup_frames = 1;
  GpuJobTimer timer(rc);
  const Trace t = capture_trace(p, timer);
  ASSERT_EQ(t.cost_ms.size(), 4 * t.boxes.size());
  for (const float ms : t.cost_ms) {
    ASSERT_TRUE(std::isfinite(ms));
    ASSERT_GT(ms, 0.0f);
  }
}

TEST(Gpu, AFailingCudaCallThrowsNamingTheCallAndTheError) {
  REQUIRE_GPU();
  // 16000³ floats (16 TB) cannot be allocated.
  const BrickGrid grid({16000, 16000, 16000}, 16000);
  try {
    Raycaster rc(grid, ProceduralSpec{}, VoxelType::float32);
    FAIL() << "a 16 TB texture was allocated";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("cudaMalloc3DArray: cudaError", 0), 0u) << m;
  }
}

}  // namespace
}  // namespace brickyard::gpu
