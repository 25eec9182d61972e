// Where a frame's end-to-end time goes (FrameBreakdown), on frames small enough to follow by hand. Numbers: 1 Gb/s is
// 0.125 bytes/ns, so 1,000,000 bytes take 8 ms and 125 bytes 1000 ns; a sub-image of 62,500 pixels at 16 bytes per
// pixel is those 1,000,000 bytes.
#include <gtest/gtest.h>

#include <vector>

#include "core/rng.hpp"
#include "sim/frame_engine.hpp"
#include "sim/simulator.hpp"

namespace brickyard {
namespace {

constexpr std::int64_t kMs = 1'000'000;  // ns

struct J {
  double ms;
  std::int64_t pixels{0};
  std::int32_t upload{-1};
};

FramePlan plan_of(const std::vector<std::vector<J>>& per_device, std::vector<FrameUpload> uploads = {},
                  SimTime start = SimTime::zero()) {
  FramePlan p;
  p.start = start;
  p.device_offset.push_back(0);
  for (const auto& jobs : per_device) {
    for (const J& j : jobs) p.jobs.push_back(FrameJob{SimTime::from_ms(j.ms), j.pixels, j.upload});
    p.device_offset.push_back(static_cast<std::int32_t>(p.jobs.size()));
  }
  p.uploads = std::move(uploads);
  return p;
}

EngineParams gigabit(int devices, SimTime latency) {
  EngineParams e;
  e.devices = devices;
  e.bytes_per_ns = 0.125;
  e.latency = latency;
  return e;
}

TEST(FrameBreakdown, WithoutEffectsTheFrameIsTheLargestRenderTime) {
  FrameEngine engine(gigabit(3, SimTime::zero()));
  const FrameOutcome& o = engine.run(plan_of({{{4}, {3}}, {{9}}, {{2}}}));
  EXPECT_EQ(o.breakdown.render.ns(), 9 * kMs);
  EXPECT_EQ(o.breakdown.schedule.ns() + o.breakdown.upload_wait.ns() + o.breakdown.transfer.ns() +
                o.breakdown.composite.ns() + o.breakdown.broadcast.ns(),
            0);
  EXPECT_EQ(o.breakdown.total(), o.end);
}

TEST(FrameBreakdown, EveryNetworkEffectGetsItsOwnPartAndThePartsAddUpToTheFrame) {
  // By hand: the scheduler runs 0-2 ms. Device 0 (the compositor) renders 2-5 ms, device 1 2-12 ms. At 5 ms device 0
  // broadcasts 125 bytes to device 1 (arrives 5.002 ms). At 12 ms device 1 sends its 1,000,000-byte image (on the
  // link 12-20 ms, arrives 20.001 ms), then its 125 broadcast bytes behind it (20.000-20.001 ms, arrives 20.002 ms).
  // Compositing starts at 20.001 ms and blends 100 + 62,500 pixel layers at 0.01 ns each: 626 ns, done at
  // 20.001626 ms. The frame ends with the broadcast's arrival at 20.002 ms.
  EngineParams e = gigabit(2, SimTime::from_ns(1000));
  e.image_transfer = true;
  e.compositor = 0;
  e.bytes_per_pixel = 16;
  e.compositing = true;
  e.ns_per_pixel_layer = 0.01;
  e.timing_broadcast = true;
  e.bytes_per_job = 125;
  FrameEngine engine(e);
  const FrameOutcome& o = engine.run(plan_of({{{3, 100}}, {{10, 62'500}}}, {}, SimTime::from_ms(2)));
  EXPECT_EQ(o.end.ns(), 20 * kMs + 2000);
  EXPECT_EQ(o.breakdown.schedule.ns(), 2 * kMs);
  EXPECT_EQ(o.breakdown.render.ns(), 10 * kMs);  // device 1 finishes last
  EXPECT_EQ(o.breakdown.upload_wait.ns(), 0);
  EXPECT_EQ(o.breakdown.transfer.ns(), 8 * kMs + 1000);  // 12 ms to the image's arrival at 20.001 ms
  EXPECT_EQ(o.breakdown.composite.ns(), 626);
  EXPECT_EQ(o.breakdown.broadcast.ns(), 374);  // 20.001626 ms to 20.002 ms
  EXPECT_EQ(o.breakdown.total(), o.end);
}

TEST(FrameBreakdown, TheDeviceThatFinishesLastIsSplitIntoRenderAndUploadWait) {
  // Device 0 renders 0-10 ms. Device 1 renders 0-1 ms, then waits for its upload: C = 5 ms, 8 ms of bytes, 0.05 ms
  // latency, there at 13.05 ms; it renders 13.05-15.05 ms. The frame's chain is device 1's: 3 ms of rendering and
  // 12.05 ms of waiting, although device 0 rendered longer.
  EngineParams e = gigabit(2, SimTime::from_ns(50'000));
  e.brick_upload = true;
  e.upload_constant = SimTime::from_ms(5);
  FrameEngine engine(e);
  const FrameOutcome& o = engine.run(plan_of({{{10}}, {{1}, {2, 0, 0}}}, {FrameUpload{1, 1'000'000}}));
  EXPECT_EQ(o.end.ns(), 15 * kMs + 50'000);
  EXPECT_EQ(o.breakdown.render.ns(), 3 * kMs);
  EXPECT_EQ(o.breakdown.upload_wait.ns(), 12 * kMs + 50'000);
  EXPECT_EQ(o.breakdown.transfer.ns() + o.breakdown.composite.ns() + o.breakdown.broadcast.ns(), 0);
  EXPECT_EQ(o.breakdown.total(), o.end);
}

TEST(FrameBreakdown, ImagesThatArriveWhileOthersStillRenderCostNoTransferTime) {
  // Device 1's image arrives at 1 + 8 ms = 9 ms, before the compositor finishes rendering at 30 ms: rendering hid it.
  EngineParams e = gigabit(2, SimTime::zero());
  e.image_transfer = true;
  e.bytes_per_pixel = 16;
  FrameEngine engine(e);
  const FrameOutcome& o = engine.run(plan_of({{{30, 10}}, {{1, 62'500}}}));
  EXPECT_EQ(o.end.ns(), 30 * kMs);
  EXPECT_EQ(o.breakdown.render.ns(), 30 * kMs);
  EXPECT_EQ(o.breakdown.transfer.ns(), 0);
}

TEST(FrameBreakdown, ThePartsAddUpToTheFrameOnRandomFramesWithEveryEffect) {
  // The identity breakdown.total() == end, checked on frames no one computed by hand.
  EngineParams e = gigabit(5, SimTime::from_ns(3000));
  e.image_transfer = true;
  e.compositor = 2;
  e.bytes_per_pixel = 8;
  e.compositing = true;
  e.ns_per_pixel_layer = 0.4;
  e.timing_broadcast = true;
  e.bytes_per_job = 16;
  e.brick_upload = true;
  e.upload_constant = SimTime::from_ms(1);
  FrameEngine engine(e);
  Rng rng(7);
  for (int frame = 0; frame < 200; ++frame) {
    std::vector<std::vector<J>> jobs(5);
    std::vector<FrameUpload> uploads;
    for (auto& device_jobs : jobs) {
      const auto n = rng.below(5);
      for (std::uint64_t k = 0; k < n; ++k) {
        J j{rng.uniform(0.01, 5.0), static_cast<std::int64_t>(rng.below(200'000))};
        if (rng.below(6) == 0) {
          j.upload = static_cast<std::int32_t>(uploads.size());
          uploads.push_back(FrameUpload{static_cast<std::int32_t>(&device_jobs - jobs.data()),
                                        static_cast<std::int64_t>(rng.below(4'000'000))});
        }
        device_jobs.push_back(j);
      }
    }
    const FrameOutcome& o =
        engine.run(plan_of(jobs, uploads, SimTime::from_ns(static_cast<std::int64_t>(rng.below(100'000)))));
    ASSERT_EQ(o.breakdown.total(), o.end) << "frame " << frame;
    for (const SimTime part : {o.breakdown.schedule, o.breakdown.render, o.breakdown.upload_wait, o.breakdown.transfer,
                               o.breakdown.composite, o.breakdown.broadcast}) {
      ASSERT_GE(part.ns(), 0) << "frame " << frame;
    }
  }
}

// A run with every network effect: each frame's parts add up to its frame time, the means to the mean frame time, and
// the mean bytes per frame is the mean of the frames' bytes. (27 bricks of 32³ in 96³, a 48² image, 4 devices.)
TEST(FrameBreakdown, ARunsMeanPartsAddUpToItsMeanFrameTime) {
  SimConfig c;
  c.scene.volume = {96, 96, 96};
  c.scene.brick_size = 32;
  c.scene.image_width = 48;
  c.scene.image_height = 48;
  c.cluster.devices = 4;
  c.cluster.memory_mib = {1};
  c.cluster.reserve_mib = 0;
  c.camera.frames = 12;
  c.costs.subsample = 2;
  c.policy.r_ms = 0.0005;
  c.policy.limits.min_edge = 4;
  c.costs.coefficients = {1e-6, 1e-5, 1e-4};
  c.effects.image_transfer.emplace();
  c.effects.compositing.emplace();
  c.effects.timing_broadcast.emplace();
  c.effects.scheduler_time.emplace();
  const RunResult r = simulate(c);
  ASSERT_EQ(r.frames.size(), 12U);
  double bytes = 0;
  for (const FrameRecord& f : r.frames) {
    const FrameTimeParts& p = f.parts;
    const double sum = p.schedule_ms + p.render_ms + p.upload_wait_ms + p.transfer_ms + p.composite_ms + p.broadcast_ms;
    EXPECT_NEAR(sum, f.frame_ms, 1e-12 * f.frame_ms) << "frame " << f.frame;
    EXPECT_GT(p.schedule_ms, 0);  // 50 ns per job
    EXPECT_LE(p.render_ms, f.max_render_ms);
    bytes += static_cast<double>(f.bytes_moved);
  }
  const FrameTimeParts& m = r.metrics.frame_parts;
  const double sum = m.schedule_ms + m.render_ms + m.upload_wait_ms + m.transfer_ms + m.composite_ms + m.broadcast_ms;
  EXPECT_NEAR(sum, r.metrics.mean_frame_ms, 1e-12 * r.metrics.mean_frame_ms);
  EXPECT_GT(m.transfer_ms + m.composite_ms, 0);
  EXPECT_DOUBLE_EQ(r.metrics.bytes_moved_per_frame, bytes / 12);
}

}  // namespace
}  // namespace brickyard
