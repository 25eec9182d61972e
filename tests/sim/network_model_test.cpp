// The network ladder (sim/network.hpp) in the engine and the simulator, against hand-computed transfer times.
// Numbers: 1 Gb/s = 0.125 bytes/ns, so a 1,000,000-byte sub-image (62,500 pixels of 16 bytes) takes 8 ms alone and
// 16 ms when two share one link.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/frame_engine.hpp"
#include "sim/frame_replay.hpp"
#include "sim/network.hpp"
#include "sim/simulator.hpp"
#include "small_scene.hpp"

namespace brickyard {
namespace {

constexpr std::int64_t kMs = 1'000'000;     // ns
constexpr std::int64_t kMegabyte = 62'500;  // pixels of a 1,000,000-byte sub-image

// Devices 1..n-1 render one job of `ms` each and send a 1 MB sub-image to compositor 0, which renders nothing.
FramePlan senders_plan(int devices, double ms) {
  FramePlan p;
  p.device_offset = {0, 0};
  for (int d = 1; d < devices; ++d) {
    p.jobs.push_back(FrameJob{SimTime::from_ms(ms), kMegabyte, -1});
    p.device_offset.push_back(static_cast<std::int32_t>(p.jobs.size()));
  }
  return p;
}

EngineParams images_over(NetworkModel model, int devices) {
  EngineParams e;
  e.devices = devices;
  e.image_transfer = true;
  e.bytes_per_pixel = 16;
  e.bytes_per_ns = 0.125;
  e.latency = SimTime::from_ns(50'000);
  e.network_model = model;
  return e;
}

TEST(NetworkLadder, SerialGivesEveryTransferTheWholeInboundLink) {
  FrameEngine engine(images_over(NetworkModel::serial, 3));
  // Both sub-images leave at 10 ms and each takes 8 ms + 50 µs as if alone: 18.05 ms.
  EXPECT_EQ(engine.run(senders_plan(3, 10)).end.ns(), 18 * kMs + 50'000);
}

TEST(NetworkLadder, FairSharesTheCompositorsInboundLink) {
  FrameEngine engine(images_over(NetworkModel::fair, 3));
  // Two transfers of 1 MB share 0.125 bytes/ns from 10 ms: both done at 10 + 16 ms, arriving 50 µs later.
  EXPECT_EQ(engine.run(senders_plan(3, 10)).end.ns(), 26 * kMs + 50'000);
}

TEST(NetworkLadder, OffDeliversEveryMessageWhenItIsSent) {
  FrameEngine engine(images_over(NetworkModel::off, 3));
  const FrameOutcome& o = engine.run(senders_plan(3, 10));
  EXPECT_EQ(o.end.ns(), 10 * kMs);  // the render time alone
  EXPECT_EQ(o.bytes_moved, 2'000'000);
  EXPECT_EQ(o.events, 4);  // two jobs, two arrivals
}

TEST(NetworkLadder, Lv08FactorsScaleLatencyAndBandwidthAsSimGridDoes) {
  NetworkParams n;  // 50 µs, 1 Gb/s
  n.factors = NetworkFactors::lv08;
  const NetworkParams e = effective_network(n);
  EXPECT_DOUBLE_EQ(e.latency_us, 650.5);          // 50 × 13.01
  EXPECT_DOUBLE_EQ(e.bandwidth_gbps, 0.97);       // 1 × 0.97
  EXPECT_DOUBLE_EQ(flow_cap_gbps(n), 335.54432);  // 4,194,304 B / (2 × 50 µs) = 41.94304 GB/s
  EngineParams p = images_over(NetworkModel::fair, 2);
  p.latency = SimTime::from_ns_rounded(e.latency_us * 1e3);
  p.bytes_per_ns = e.bandwidth_gbps / 8.0;
  p.flow_bytes_per_ns = flow_cap_gbps(n) / 8.0;
  FrameEngine engine(p);
  // 1,000,000 B at 0.12125 B/ns = 8,247,422.68 ns, rounded up to 8,247,423; then 650,500 ns of latency.
  EXPECT_EQ(engine.run(senders_plan(2, 10)).end.ns(), 10 * kMs + 8'247'423 + 650'500);
  NetworkParams none;
  EXPECT_EQ(effective_network(none).latency_us, 50);
  EXPECT_TRUE(std::isinf(flow_cap_gbps(none)));
}

TEST(NetworkLadder, ATransferNeverRunsFasterThanTheFlowCap) {
  EngineParams p = images_over(NetworkModel::fair, 3);
  p.flow_bytes_per_ns = 0.05;  // below half the link: sharing never binds
  FrameEngine engine(p);
  // Each 1 MB at 0.05 B/ns: 20 ms from 10 ms, both at once; then 50 µs.
  EXPECT_EQ(engine.run(senders_plan(3, 10)).end.ns(), 30 * kMs + 50'000);
}

TEST(NetworkLadder, DirectSendSplitsEveryImageOverTheCompositorsLinks) {
  EngineParams p = images_over(NetworkModel::fair, 3);
  p.compositors = 2;  // regions on nodes 0 and 1
  p.compositing = true;
  p.ns_per_pixel_layer = 1.0;
  FramePlan plan;
  plan.device_offset = {0, 0, 0, 1};  // only device 2 renders: one 10 ms job of 2 MB (125,000 pixels)
  plan.jobs.push_back(FrameJob{SimTime::from_ms(10), 2 * kMegabyte, -1});
  FrameEngine engine(p);
  const FrameOutcome& o = engine.run(plan);
  // Device 2 sends 1 MB to node 0, then 1 MB to node 1 (one after another: its uplink): arrivals at
  // 18.05 and 26.05 ms. Each region blends its 62,500 pixels in 62.5 µs: the frame ends at 26.1125 ms.
  EXPECT_EQ(o.end.ns(), 26 * kMs + 50'000 + 62'500);
  EXPECT_EQ(o.bytes_moved, 2'000'000);
  EXPECT_EQ(direct_send_part(7, 0, 3) + direct_send_part(7, 1, 3) + direct_send_part(7, 2, 3), 7);
}

TEST(NetworkLadder, TheEngineLeavesTheReferenceToAReplayer) {
  EXPECT_THROW(FrameEngine(images_over(NetworkModel::simgrid, 2)), std::invalid_argument);
}

TEST(NetworkLadder, AModelWithoutNetworkEffectsAddsNoEvents) {
  for (const NetworkModel m : {NetworkModel::off, NetworkModel::serial, NetworkModel::fair}) {
    for (const NetworkFactors f : {NetworkFactors::none, NetworkFactors::lv08}) {
      SimConfig c = small_config();
      c.cluster.network.model = m;
      c.cluster.network.factors = f;
      const RunResult r = simulate(c, {});
      for (const FrameRecord& fr : r.frames) {
        EXPECT_EQ(fr.events, fr.jobs) << to_string(m) << ' ' << to_string(f);
        EXPECT_EQ(fr.frame_ms, fr.max_render_ms);
      }
    }
  }
}

TEST(NetworkLadder, OffLeavesOnlyRenderingAndCompositing) {
  SimConfig c = small_config();
  c.effects.image_transfer = ImageTransferEffect{};
  c.effects.compositing = CompositingEffect{};
  c.effects.timing_broadcast = TimingBroadcastEffect{};
  c.cluster.network.model = NetworkModel::off;
  const RunResult off = simulate(c, {});
  c.cluster.network.model = NetworkModel::fair;
  const RunResult fair = simulate(c, {});
  ASSERT_EQ(off.frames.size(), fair.frames.size());
  for (std::size_t f = 0; f < off.frames.size(); ++f) {
    EXPECT_EQ(off.frames[f].events, off.frames[f].jobs + 1);  // the jobs and the compositing
    EXPECT_EQ(off.frames[f].bytes_moved, 0);
    EXPECT_LT(off.frames[f].frame_ms, fair.frames[f].frame_ms);
  }
}

TEST(NetworkLadder, OurModelsRefuseATopologyBeyondTheStar) {
  SimConfig c = small_config();
  c.cluster.network.topology = NetworkTopology::backbone;
  try {
    validate_config(c);
    FAIL() << "accepted a backbone for the fair model";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "cluster.network.topology: expected star for model fair (backbone and fat_tree need model simgrid), "
                 "got backbone");
  }
}

TEST(NetworkLadder, TheReferenceIsRefusedWhereNoReplayerIsRegistered) {
  SimConfig c = small_config();
  c.effects.image_transfer = ImageTransferEffect{};
  c.cluster.network.model = NetworkModel::simgrid;
  const bool had = has_frame_replayer();
  if (had) GTEST_SKIP() << "a replayer is registered in this process";
  EXPECT_THROW(simulate(c, {}), std::invalid_argument);
}

}  // namespace
}  // namespace brickyard
