// brickyard render's pieces without MPI: one device's render loop, the prediction from measured times, the
// experiment file's "render" section.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/camera.hpp"
#include "experiments/commands.hpp"
#include "experiments/config.hpp"
#include "experiments/render_loop.hpp"
#include "experiments/render_prediction.hpp"
#include "gpu/cpu_raycaster.hpp"
#include "tests/support/trace_fixture.hpp"

namespace brickyard {
namespace {

SimConfig small_config() {
  SimConfig c;
  c.scene.volume = {48, 48, 48};
  c.scene.voxel_bytes = 2;
  c.scene.brick_size = 16;
  c.scene.image_width = 64;
  c.scene.image_height = 56;
  c.cluster.devices = 1;
  c.cluster.memory_mib = {64};
  c.cluster.reserve_mib = 0;
  c.policy.limits.max_depth = 3;
  c.camera.frames = 3;
  c.camera.max_distance = 1.0;
  c.effects.compositing = CompositingEffect{};
  return c;
}

RenderOptions options() {
  RenderOptions o;
  o.volume = {gpu::ProceduralKind::shells, 4};
  o.ert = 1.0;  // no early termination: split and whole-brick renders then take the same samples
  return o;
}

TEST(RenderLoop, OneDevicesRunReplaysAlikeAndCompositesTheOneProcessImage) {
  RenderSetup setup{small_config(), options(), std::nullopt, {}};
  std::vector<gpu::Image> images;
  setup.on_frame = [&](const RenderFrameResult&, const gpu::Image& image) { images.push_back(image); };
  const RenderResult r = render_distributed(setup, 0, 1);
  ASSERT_TRUE(r.compositor);
  ASSERT_EQ(r.frames.size(), 3u);
  ASSERT_EQ(images.size(), 3u);
  // One device never splits (Eq. 2: a = total / (1 · 1²) is the whole frame); split jobs on 2 and 3 ranks are
  // checked by tests/render_smoke.sh (the replay's per-device times and the image).
  for (const RenderFrameResult& f : r.frames) {
    EXPECT_EQ(f.jobs, 27);
    EXPECT_GE(f.frame_ms, f.max_render_ms);
    EXPECT_EQ(f.device_render_ms.size(), 1u);
  }

  // The replay of the measured times schedules the same jobs: per device, the same render time every frame.
  const RunResult p = predict(setup.config, r.measured, r.effects);
  ASSERT_EQ(p.frames.size(), 3u);
  for (std::size_t f = 0; f < 3; ++f) {
    EXPECT_EQ(p.frames[f].jobs, r.frames[f].jobs) << f;
    EXPECT_NEAR(p.frames[f].device_render_ms[0], r.frames[f].device_render_ms[0], 1e-6 * r.frames[f].jobs) << f;
  }

  // The image equals the existing one-process render of whole bricks (render-frame's path), within the float
  // rounding the seam test allows (1e-5).
  const BrickGrid grid(setup.config.scene.volume, setup.config.scene.brick_size);
  const gpu::CpuRaycaster whole(gpu::generate_volume(options().volume, grid.volume(), gpu::VoxelType::uint16), grid);
  gpu::RenderSettings s;
  s.step = 1.0;
  s.ert_opacity = 1.0;
  s.tf = gpu::make_transfer_function("ct", 1.0);
  CameraPathParams cp = setup.config.camera;
  cp.volume = grid.volume();
  const std::vector<CameraPose> poses = camera_path(cp);
  double mass = 0;
  for (std::size_t f = 0; f < 3; ++f) {
    const Camera cam = make_camera(poses[f], setup.config.scene.fov_y_deg, 64, 56);
    const gpu::Image want = whole.render_frame(cam, gpu::brick_jobs(grid), s, gpu::Precision::single);
    double worst = 0;
    for (std::size_t i = 0; i < want.pixels.size(); ++i) {
      const gpu::Pixel &a = want.pixels[i], &b = images[f].pixels[i];
      worst = std::max({worst, std::abs(double{a.r} - b.r), std::abs(double{a.g} - b.g), std::abs(double{a.b} - b.b),
                        std::abs(double{a.a} - b.a)});
      mass += a.a;
    }
    EXPECT_LE(worst, 1e-5) << "frame " << f;
  }
  EXPECT_GT(mass, 100.0) << "the frames must show the volume";
}

TEST(RenderPrediction, OneDeviceRendersItsJobsBackToBack) {
  SimConfig c = small_config();
  c.policy.variant = PolicyVariant::no_split;
  // Two frames of whole-brick jobs; brick b takes 0.1 + 0.01 b ms in frame 0 and twice that in frame 1.
  const Trace t = hand_built_trace(c, 2, 0, [](std::int32_t f, const JobBox& j) {
    return static_cast<float>((0.1 + 0.01 * j.brick.value()) * (f + 1));
  });
  ASSERT_EQ(t.boxes.size(), 27u);
  std::vector<MeasuredFrame> frames(2);
  double sum[2] = {0, 0};
  for (std::size_t f = 0; f < 2; ++f) {
    frames[f].boxes = t.boxes;
    frames[f].ms.assign(t.cost_ms.begin() + static_cast<std::ptrdiff_t>(27 * f),
                        t.cost_ms.begin() + static_cast<std::ptrdiff_t>(27 * (f + 1)));
    for (const float ms : frames[f].ms) sum[f] += static_cast<double>(ms);
  }
  MeasuredEffects fx;
  fx.network_effects = false;
  fx.ns_per_pixel_layer = 0;
  const RunResult p = predict(c, frames, fx);
  ASSERT_EQ(p.frames.size(), 2u);
  for (int f = 0; f < 2; ++f) {
    // By hand: one device renders all 27 jobs one after another (each rounded to whole ns).
    EXPECT_NEAR(p.frames[f].max_render_ms, sum[f], 27e-6) << f;
    // The frame adds the scheduler's own (measured, microseconds) time and nothing else.
    EXPECT_GE(p.frames[f].frame_ms, p.frames[f].max_render_ms);
    EXPECT_LT(p.frames[f].frame_ms, p.frames[f].max_render_ms + 5.0);
  }
}

TEST(RenderPrediction, AJobBoxTheSplitRuleCannotReachIsRefused) {
  SimConfig c = small_config();
  std::vector<MeasuredFrame> frames(1);
  JobBox deep{BrickId(0)};
  deep.level = {4, 0, 0};  // deeper than max_depth 3
  frames[0].boxes = {deep};
  frames[0].ms = {1.0f};
  EXPECT_THROW((void)measured_trace(c, frames), std::invalid_argument);
}

TEST(RenderOptionsSection, IsReadWithEveryKeyAndRefusesUnknownKeysAndBadValues) {
  const Json doc = Json::parse(
      R"({"source": "marschner-lobb", "volume_seed": 3, "tf": "ramp", "ert": 1, "threads": 2, "png_frames": [1, 4],
          "backend": "cpu", "memory_mib": 8})");
  const RenderOptions o = read_render_options(doc, JsonWhere("e.json") / "render");
  EXPECT_EQ(o.volume.kind, gpu::ProceduralKind::marschner_lobb);
  EXPECT_EQ(o.volume.seed, 3u);
  EXPECT_EQ(o.tf, "ramp");
  EXPECT_EQ(o.ert, 1.0);
  EXPECT_EQ(o.threads, 2);
  EXPECT_EQ(o.png_frames, (std::vector<std::int32_t>{1, 4}));
  EXPECT_EQ(o.backend, RenderBackend::cpu);
  EXPECT_EQ(o.memory_mib, 8);
  EXPECT_EQ(render_options_json(o), doc);
  try {
    (void)read_render_options(Json::parse(R"({"thread": 2})"), JsonWhere("e.json") / "render");
    FAIL() << "an unknown key was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("e.json: /render/thread"), std::string::npos) << e.what();
  }
  try {
    (void)read_render_options(Json::parse(R"({"ert": 0})"), JsonWhere("e.json") / "render");
    FAIL() << "ert 0 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("e.json: /render/ert: expected"), std::string::npos) << e.what();
  }
}

TEST(RenderOptionsSection, IsCheckedByTheExperimentLoaderToo) {
  EXPECT_NO_THROW((void)parse_experiment(Json::parse(R"({"render": {"threads": 2}})"), "e.json", ""));
  EXPECT_THROW((void)parse_experiment(Json::parse(R"({"render": {"threads": 0}})"), "e.json", ""), InputError);
}

TEST(RenderLoop, RefusesEffectsTheRealRendererDoesNotHaveAndAWrongDeviceCount) {
  SimConfig c = small_config();
  EXPECT_NO_THROW(check_renderable(c, 1));
  EXPECT_THROW(check_renderable(c, 2), std::invalid_argument);
  c.effects.estimate_noise = EstimateNoiseEffect{};
  EXPECT_THROW(check_renderable(c, 1), std::invalid_argument);
}

}  // namespace
}  // namespace brickyard
