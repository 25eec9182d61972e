// The SimGrid reference (sim/simgrid/) against hand-computed transfer times and against our fair model. SimGrid
// keeps time in floating-point seconds, so end times are compared with relative tolerances. Skipped, with the
// reason, in builds that did not find SimGrid. Numbers: 1 Gb/s = 125,000,000 bytes/s, so a 1,000,000-byte
// sub-image (62,500 pixels of 16 bytes) takes 8 ms alone.
#include <gtest/gtest.h>

#include <vector>

#include "core/rng.hpp"
#include "sim/frame_engine.hpp"
#include "sim/frame_replay.hpp"
#include "sim/network.hpp"
#include "sim/simulator.hpp"
#include "small_scene.hpp"
#if BRICKYARD_HAVE_SIMGRID
#include "sim/simgrid/simgrid_replay.hpp"
#endif

namespace brickyard {
namespace {

#if BRICKYARD_HAVE_SIMGRID
#define REQUIRE_SIMGRID()
#else
#define REQUIRE_SIMGRID() GTEST_SKIP() << "SimGrid was not found at configure time (libsimgrid-dev)"
#endif

constexpr std::int64_t kMegabyte = 62'500;  // pixels

// Device d renders jobs[d] (ms, pixels) in order; the compositor is device 0.
FramePlan plan_of(const std::vector<std::vector<std::pair<double, std::int64_t>>>& per_device) {
  FramePlan p;
  p.device_offset.push_back(0);
  for (const auto& jobs : per_device) {
    for (const auto& [ms, pixels] : jobs) p.jobs.push_back(FrameJob{SimTime::from_ms(ms), pixels, -1});
    p.device_offset.push_back(static_cast<std::int32_t>(p.jobs.size()));
  }
  return p;
}

EngineParams images(int devices, double latency_us, double gbps) {
  EngineParams e;
  e.devices = devices;
  e.image_transfer = true;
  e.bytes_per_pixel = 16;
  e.latency = SimTime::from_ns_rounded(latency_us * 1e3);
  e.bytes_per_ns = gbps / 8.0;
  return e;
}

NetworkParams network(double latency_us, double gbps) {
  NetworkParams n;
  n.latency_us = latency_us;
  n.bandwidth_gbps = gbps;
  n.model = NetworkModel::simgrid;
  return n;
}

double simgrid_end_ms(const EngineParams& e, const NetworkParams& n, const FramePlan& plan) {
#if BRICKYARD_HAVE_SIMGRID
  return make_simgrid_replayer(e, n)->run(plan).end.ms();
#else
  (void)e, (void)n, (void)plan;
  return 0;
#endif
}

TEST(SimGridReplay, OneTransferTakesLatencyPlusBytesOverBandwidth) {
  REQUIRE_SIMGRID();
  // 10 ms of rendering, 8 ms for 1 MB at 1 Gb/s, 50 µs: 18.05 ms.
  EXPECT_NEAR(simgrid_end_ms(images(2, 50, 1), network(50, 1), plan_of({{}, {{10, kMegabyte}}})), 18.05, 18.05e-9);
}

TEST(SimGridReplay, TwoTransfersShareTheCompositorsLinkFairly) {
  REQUIRE_SIMGRID();
  // 2 MB through one 1 Gb/s link from 10 ms: 16 ms, then 50 µs: 26.05 ms, as in our fair model.
  const FramePlan plan = plan_of({{}, {{10, kMegabyte}}, {{10, kMegabyte}}});
  EXPECT_NEAR(simgrid_end_ms(images(3, 50, 1), network(50, 1), plan), 26.05, 26.05e-9);
  FrameEngine ours(images(3, 50, 1));
  EXPECT_EQ(ours.run(plan).end.ns(), 26'050'000);
}

TEST(SimGridReplay, Lv08MultipliesLatencyBy13AndBandwidthBy097) {
  REQUIRE_SIMGRID();
  NetworkParams n = network(50, 1);
  n.factors = NetworkFactors::lv08;
  // 10 ms + 1e6 B / (0.97 × 1.25e8 B/s) = 8.24742268 ms + 13.01 × 50 µs = 0.6505 ms: 18.89792268 ms, which the
  // replay reports in whole nanoseconds.
  EXPECT_NEAR(simgrid_end_ms(images(2, 50, 1), n, plan_of({{}, {{10, kMegabyte}}})), 18.89792268, 0.6e-6);
}

TEST(SimGridReplay, ABackboneBelowTheNodeLinksLimitsEveryTransfer) {
  REQUIRE_SIMGRID();
  NetworkParams n = network(50, 1);
  n.topology = NetworkTopology::backbone;
  n.backbone_gbps = 0.5;
  // 1 MB at 0.5 Gb/s: 16 ms from 10 ms, then 50 µs.
  EXPECT_NEAR(simgrid_end_ms(images(2, 50, 1), n, plan_of({{}, {{10, kMegabyte}}})), 26.05, 26.05e-9);
}

TEST(SimGridReplay, Lv08CrossTrafficLoadsASharedBackboneBackwards) {
  REQUIRE_SIMGRID();
  NetworkParams n = network(0, 1);
  n.factors = NetworkFactors::lv08;
  n.topology = NetworkTopology::backbone;
  n.backbone_gbps = 0.5;
  // No latency (so no TCP window either). LV08 scales the backbone's 62.5 MB/s by 0.97, and the flow shares it
  // with 5% of itself going backwards: 0.97 × 62.5 / 1.05 = 57.738095 MB/s, so 1 MB takes 17.3195876 ms.
  EXPECT_NEAR(simgrid_end_ms(images(2, 0, 1), n, plan_of({{}, {{10, kMegabyte}}})), 27.3195876, 0.6e-6);
}

TEST(SimGridReplay, AFatTreeLimitsOnlyTransfersBetweenLeaves) {
  REQUIRE_SIMGRID();
  NetworkParams n = network(50, 1);
  n.topology = NetworkTopology::fat_tree;
  n.leaf_size = 2;  // leaves {0, 1}, {2, 3}
  n.uplink_gbps = 0.25;
  // Both send from 10 ms. Device 2 crosses the spine at 0.25 Gb/s: 1 MB in 32 ms. Device 1 shares only the
  // compositor's link and gets the other 0.75 Gb/s (done after 10.67 ms). The frame ends at 10 + 32 + 0.05 ms.
  const FramePlan plan = plan_of({{}, {{10, kMegabyte}}, {{10, kMegabyte}}, {}});
  EXPECT_NEAR(simgrid_end_ms(images(4, 50, 1), n, plan), 42.05, 42.05e-9);
}

TEST(SimGridReplay, DirectSendSendsEveryShareAtOnce) {
  REQUIRE_SIMGRID();
  EngineParams e = images(3, 50, 1);
  e.compositors = 2;
  e.compositing = true;
  e.ns_per_pixel_layer = 1.0;
  // Device 2's two 1 MB shares leave together at 10 ms and share its 1 Gb/s uplink: both done at 26 ms,
  // arriving at 26.05 ms; each region blends 62,500 pixels in 62.5 µs: 26.1125 ms.
  const FramePlan plan = plan_of({{}, {}, {{10, 2 * kMegabyte}}});
  EXPECT_NEAR(simgrid_end_ms(e, network(50, 1), plan), 26.1125, 0.6e-6);
}

TEST(SimGridReplay, OneImagePerDeviceGivesOurFairModelsEndTimes) {
  REQUIRE_SIMGRID();
  // With one sub-image per sender, max-min fairness on the one shared link is our processor sharing: the two
  // simulators agree to SimGrid's float rounding and our whole-nanosecond finish times.
  Rng rng = Rng::stream(7, 0);
  for (int frame = 0; frame < 20; ++frame) {
    std::vector<std::vector<std::pair<double, std::int64_t>>> jobs(8);
    for (std::size_t d = 1; d < jobs.size(); ++d) {
      jobs[d].emplace_back(rng.uniform(0.5, 8.0), static_cast<std::int64_t>(rng.uniform(1, 0.35 * 1048576)));
    }
    const FramePlan plan = plan_of(jobs);
    for (const double gbps : {1.0, 10.0, 100.0}) {
      FrameEngine ours(images(8, 2, gbps));
      const double expected = ours.run(plan).end.ms();
      EXPECT_NEAR(simgrid_end_ms(images(8, 2, gbps), network(2, gbps), plan), expected, 1e-6 * expected)
          << "frame " << frame << " at " << gbps << " Gb/s";
    }
  }
}

TEST(SimGridReplay, ASimulationWithTheReferenceStaysCloseToTheFairModel) {
  REQUIRE_SIMGRID();
#if BRICKYARD_HAVE_SIMGRID
  register_frame_replayer(make_simgrid_replayer);
#endif
  SimConfig c = small_config();
  c.camera.frames = 6;
  c.effects.image_transfer = ImageTransferEffect{};
  c.effects.compositing = CompositingEffect{};
  c.effects.timing_broadcast = TimingBroadcastEffect{};
  const RunResult fair = simulate(c, {});
  c.cluster.network.model = NetworkModel::simgrid;
  const RunResult ref = simulate(c, {});
  ASSERT_EQ(fair.frames.size(), ref.frames.size());
  for (std::size_t f = 0; f < fair.frames.size(); ++f) {
    EXPECT_EQ(ref.frames[f].max_render_ms, fair.frames[f].max_render_ms);  // the network changes no render time
    EXPECT_EQ(ref.frames[f].bytes_moved, fair.frames[f].bytes_moved);
    EXPECT_GT(ref.frames[f].frame_ms, ref.frames[f].max_render_ms);
  }
  // The models differ in how a node's own messages share its uplink (SimGrid: at once; ours: one after another),
  // not in what crosses the compositor's link, which both keep busy while it has work: the frames end close.
  EXPECT_NEAR(ref.metrics.mean_frame_ms, fair.metrics.mean_frame_ms, 0.01 * fair.metrics.mean_frame_ms);
}

}  // namespace
}  // namespace brickyard
