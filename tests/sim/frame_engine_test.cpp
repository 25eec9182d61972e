// Hand-computed frames. Numbers: 1 Gb/s = 0.125 bytes/ns, so 1,000,000 bytes take 8 ms; a sub-image of 62,500
// pixels at 16 bytes per pixel is those 1,000,000 bytes.
#include "sim/frame_engine.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "frame_plans.hpp"

namespace brickyard {
namespace {

using test_plans::gigabit;
using test_plans::J;
using test_plans::kMegabytePixels;
using test_plans::kMs;
using test_plans::plan_of;

EngineParams with_images(EngineParams e, int compositor = 0) {
  e.image_transfer = true;
  e.compositor = compositor;
  e.bytes_per_pixel = 16;
  return e;
}

TEST(FrameEngine, RenderOnlyDevicesRenderTheirJobsBackToBack) {
  FrameEngine engine(gigabit(2));
  const FrameOutcome& o = engine.run(plan_of({{{10}, {5}}, {{7}}}));
  EXPECT_EQ(o.busy[0].ns(), 15 * kMs);
  EXPECT_EQ(o.busy[1].ns(), 7 * kMs);
  EXPECT_EQ(o.end.ns(), 15 * kMs);  // the frame ends with the slowest device
  EXPECT_EQ(o.events, 3);           // one per job, nothing else
  EXPECT_EQ(o.bytes_moved, 0);
}

TEST(FrameEngine, OneTransferTakesLatencyPlusBytesOverBandwidth) {
  FrameEngine engine(with_images(gigabit(2, SimTime::from_ns(50'000))));
  const FrameOutcome& o = engine.run(plan_of({{}, {{10, kMegabytePixels}}}));
  EXPECT_EQ(o.end.ns(), 10 * kMs + 8 * kMs + 50'000);
  EXPECT_EQ(o.busy[1].ns(), 10 * kMs);
  EXPECT_EQ(o.bytes_moved, 1'000'000);
  EXPECT_EQ(o.events, 3);  // job done, last byte sent, arrived
}

TEST(FrameEngine, TheCompositorsOwnJobsNeedNoTransfer) {
  FrameEngine engine(with_images(gigabit(2)));
  const FrameOutcome& o = engine.run(plan_of({{{10, kMegabytePixels}}, {}}));
  EXPECT_EQ(o.end.ns(), 10 * kMs);
  EXPECT_EQ(o.bytes_moved, 0);
  EXPECT_EQ(o.events, 1);
}

TEST(FrameEngine, TwoConcurrentTransfersIntoTheCompositorEachTakeTwiceAsLong) {
  FrameEngine engine(with_images(gigabit(3)));
  const FrameOutcome& o = engine.run(plan_of({{}, {{10, kMegabytePixels}}, {{10, kMegabytePixels}}}));
  EXPECT_EQ(o.end.ns(), 10 * kMs + 2 * 8 * kMs);
  EXPECT_EQ(o.bytes_moved, 2'000'000);
}

TEST(FrameEngine, ProcessorSharingRecomputesFinishTimesWhenATransferStartsAndEnds) {
  // A starts at 10 ms alone and has half its bytes after 4 ms; B joins at 14 ms and both get half the link, so A's
  // other half takes 8 ms (done at 22 ms) while B gets its first half; B's second half alone takes 4 ms (26 ms).
  FrameEngine engine(with_images(gigabit(3)));
  const FrameOutcome& o = engine.run(plan_of({{}, {{10, kMegabytePixels}}, {{14, kMegabytePixels}}}));
  EXPECT_EQ(o.end.ns(), 26 * kMs);
  EXPECT_EQ(o.events, 2 + 2 + 2);  // two jobs, two last bytes, two arrivals
}

TEST(FrameEngine, SendingOverlapsTheNextJobsRender) {
  // Image 1 is sent 10-18 ms while job 2 renders 10-20 ms; image 2 is sent 20-28 ms.
  FrameEngine engine(with_images(gigabit(2, SimTime::from_ns(1000))));
  const FrameOutcome& o = engine.run(plan_of({{}, {{10, kMegabytePixels}, {10, kMegabytePixels}}}));
  EXPECT_EQ(o.busy[1].ns(), 20 * kMs);
  EXPECT_EQ(o.end.ns(), 28 * kMs + 1000);
}

TEST(FrameEngine, ANodeSendsItsImagesOneAtATime) {
  // Jobs of 5 ms, images of 8 ms: image 2 (ready at 10 ms) waits until image 1 is out at 13 ms, then takes 8 ms.
  FrameEngine engine(with_images(gigabit(2)));
  const FrameOutcome& o = engine.run(plan_of({{}, {{5, kMegabytePixels}, {5, kMegabytePixels}}}));
  EXPECT_EQ(o.end.ns(), 21 * kMs);
}

TEST(FrameEngine, CompositingStartsWhenEveryDeviceIsDoneAndTakesItsPixelLayers) {
  EngineParams e = gigabit(2);
  e.compositing = true;
  e.ns_per_pixel_layer = 2.0;
  FrameEngine engine(e);
  const FrameOutcome& o = engine.run(plan_of({{{10, 1000}}, {{20, 3000}}}));
  EXPECT_EQ(o.end.ns(), 20 * kMs + 2 * 4000);
  EXPECT_EQ(o.events, 3);
}

TEST(FrameEngine, CompositingWaitsForTheLastSubImage) {
  EngineParams e = with_images(gigabit(2));
  e.compositing = true;
  e.ns_per_pixel_layer = 1.0;
  FrameEngine engine(e);
  // Device 0 (the compositor) is done at 30 ms; device 1's image arrives at 10 + 8 = 18 ms.
  const FrameOutcome& a = engine.run(plan_of({{{30, 100}}, {{10, kMegabytePixels}}}));
  EXPECT_EQ(a.end.ns(), 30 * kMs + (100 + kMegabytePixels));
  // Device 0 is done at 5 ms; the image arrives at 18 ms.
  const FrameOutcome& b = engine.run(plan_of({{{5, 100}}, {{10, kMegabytePixels}}}));
  EXPECT_EQ(b.end.ns(), 18 * kMs + (100 + kMegabytePixels));
}

TEST(FrameEngine, TimingBroadcastSendsEveryNodesJobTimesToEveryOtherNode) {
  // 125 bytes per job take 1000 ns at 1 Gb/s; latency 1000 ns.
  //   node 2 (1 job) done at 1 ms: to 0 over 1.000-1.001 (arrives 1.002), to 1 over 1.001-1.002 (arrives 1.003);
  //   node 0 (2 jobs) done at 2 ms: to 1 over 2.000-2.002 (arrives 2.003), to 2 over 2.002-2.004 (arrives 2.005);
  //   node 1 (1 job) done at 3 ms: to 2 over 3.000-3.001 (arrives 3.002), to 0 over 3.001-3.002 (arrives 3.003).
  EngineParams e = gigabit(3, SimTime::from_ns(1000));
  e.timing_broadcast = true;
  e.bytes_per_job = 125;
  FrameEngine engine(e);
  const FrameOutcome& o = engine.run(plan_of({{{1}, {1}}, {{3}}, {{1}}}));
  EXPECT_EQ(o.end.ns(), 3 * kMs + 3000);
  EXPECT_EQ(o.bytes_moved, 2 * 250 + 4 * 125);
  EXPECT_EQ(o.events, 4 + 6 * 2);  // 4 jobs; per message its last byte and its arrival
}

TEST(FrameEngine, ANodeWithoutJobsStillTellsTheOthersAfterTheLatency) {
  EngineParams e = gigabit(2, SimTime::from_ns(500));
  e.timing_broadcast = true;
  e.bytes_per_job = 16;
  FrameEngine engine(e);
  const FrameOutcome& o = engine.run(plan_of({{}, {}}));
  EXPECT_EQ(o.end.ns(), 500);
  EXPECT_EQ(o.events, 2);  // two empty messages: arrivals only
}

TEST(FrameEngine, BrickUploadCostsTheConstantPlusTheTransferAndTheJobWaitsForIt) {
  // The resident job renders 0-1 ms; the upload takes C = 5 ms, then 8 ms of bytes, then 0.05 ms: the job that
  // needs it renders 13.05-15.05 ms.
  EngineParams e = gigabit(1, SimTime::from_ns(50'000));
  e.brick_upload = true;
  e.upload_constant = SimTime::from_ms(5);
  FrameEngine engine(e);
  const FrameOutcome& o = engine.run(plan_of({{{1}, {2, 0, 0}}}, {FrameUpload{0, 1'000'000}}));
  EXPECT_EQ(o.end.ns(), 5 * kMs + 8 * kMs + 50'000 + 2 * kMs);
  EXPECT_EQ(o.busy[0].ns(), 3 * kMs);
  EXPECT_EQ(o.bytes_moved, 1'000'000);
  EXPECT_EQ(o.events, 2 + 3);  // two jobs; upload ready, last byte, arrival
}

TEST(FrameEngine, AnUploadThatArrivesEarlyDoesNotDelayTheJob) {
  EngineParams e = gigabit(1);
  e.brick_upload = true;
  e.upload_constant = SimTime::zero();
  FrameEngine engine(e);
  // The upload is there at 0.008 ms (1000 bytes); the job that needs it comes after 10 ms of other work.
  const FrameOutcome& o = engine.run(plan_of({{{10}, {2, 0, 0}}}, {FrameUpload{0, 1000}}));
  EXPECT_EQ(o.end.ns(), 12 * kMs);
}

TEST(FrameEngine, RenderingStartsAfterTheSchedulersRunTime) {
  FrameEngine engine(gigabit(2));
  const FrameOutcome& o = engine.run(plan_of({{{10}}, {{4}}}, {}, SimTime::from_ns(2500)));
  EXPECT_EQ(o.end.ns(), 10 * kMs + 2500);
  EXPECT_EQ(o.busy[0].ns(), 10 * kMs);
}

TEST(FrameEngine, ReusingTheEngineGivesTheSameFrameAgain) {
  EngineParams e = with_images(gigabit(4, SimTime::from_ns(300)));
  e.compositing = true;
  e.ns_per_pixel_layer = 0.5;
  e.timing_broadcast = true;
  e.bytes_per_job = 16;
  FrameEngine engine(e);
  const FramePlan p = plan_of({{{3, 500}}, {{2, 9000}, {1, 7000}}, {{4, 1234}}, {{1, 77}, {1, 88}, {1, 99}}});
  const FrameOutcome first = engine.run(p);
  (void)engine.run(plan_of({{{1, 5}}, {}, {}, {}}));
  const FrameOutcome& again = engine.run(p);
  EXPECT_EQ(again.end, first.end);
  EXPECT_EQ(again.events, first.events);
  EXPECT_EQ(again.bytes_moved, first.bytes_moved);
  EXPECT_EQ(again.busy, first.busy);
}

TEST(FrameEngine, RefusesACompositorOutsideTheCluster) {
  EngineParams e = with_images(gigabit(2), 2);
  EXPECT_THROW(FrameEngine{e}, std::invalid_argument);
}

}  // namespace
}  // namespace brickyard
