// Where a frame's end-to-end time goes (FrameBreakdown), on frames small enough to follow by hand. Numbers (see
// frame_plans.hpp): 1,000,000 bytes take 8 ms at 1 Gb/s, 125 bytes 1000 ns.
#include <gtest/gtest.h>

#include <vector>

#include "core/rng.hpp"
#include "frame_plans.hpp"
#include "sim/frame_engine.hpp"

namespace brickyard {
namespace {

using test_plans::gigabit;
using test_plans::J;
using test_plans::kMegabytePixels;
using test_plans::kMs;
using test_plans::plan_of;

// Every effect that uses the network, with the given parameters.
EngineParams with_network_effects(EngineParams e, double ns_per_pixel_layer, std::int64_t bytes_per_job) {
  e.image_transfer = true;
  e.bytes_per_pixel = 16;
  e.compositing = true;
  e.ns_per_pixel_layer = ns_per_pixel_layer;
  e.timing_broadcast = true;
  e.bytes_per_job = bytes_per_job;
  return e;
}

TEST(FrameBreakdown, WithoutEffectsTheFrameIsTheLargestRenderTime) {
  FrameEngine engine(gigabit(3));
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
  FrameEngine engine(with_network_effects(gigabit(2, SimTime::from_ns(1000)), 0.01, 125));
  const FrameOutcome& o = engine.run(plan_of({{{3, 100}}, {{10, kMegabytePixels}}}, {}, SimTime::from_ms(2)));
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
  EngineParams e = gigabit(2);
  e.image_transfer = true;
  e.bytes_per_pixel = 16;
  FrameEngine engine(e);
  const FrameOutcome& o = engine.run(plan_of({{{30, 10}}, {{1, kMegabytePixels}}}));
  EXPECT_EQ(o.end.ns(), 30 * kMs);
  EXPECT_EQ(o.breakdown.render.ns(), 30 * kMs);
  EXPECT_EQ(o.breakdown.transfer.ns(), 0);
}

TEST(FrameBreakdown, ThePartsAddUpToTheFrameOnRandomFramesWithEveryEffect) {
  // The identity breakdown.total() == end, checked on frames no one computed by hand.
  EngineParams e = with_network_effects(gigabit(5, SimTime::from_ns(3000)), 0.4, 16);
  e.compositor = 2;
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

}  // namespace
}  // namespace brickyard
