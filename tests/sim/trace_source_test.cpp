// Replaying hand-built traces: two bricks of 64³ in 128×64×64, whose per-frame costs we write ourselves.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "core/trace.hpp"
#include "sim/simulator.hpp"
#include "sim/trace_cost_source.hpp"
#include "tests/support/trace_fixture.hpp"

namespace brickyard {
namespace {

// Two devices of 2 MiB: three bricks of 66³ × 2 bytes fit, so each device holds both.
SimConfig two_brick_config() { return two_brick_trace_scene(2, 2); }

// costs[f][b]: brick b's whole-brick cost in frame f; the header allows boxes down to max_depth.
Trace two_brick_trace(const SimConfig& c, const std::vector<std::vector<float>>& costs, int max_depth = 0) {
  Trace t = hand_built_trace(c, static_cast<std::int32_t>(costs.size()), 0, [&](std::int32_t f, const JobBox& j) {
    return costs[static_cast<std::size_t>(f)][j.brick.index()];
  });
  t.header.max_depth = max_depth;
  return t;
}

std::string write(const Trace& t, const std::string& name) { return write_test_trace(t, "sim_" + name); }

TEST(TraceSource, OneDeviceRendersTheCostsWrittenIntoTheTrace) {
  SimConfig c = two_brick_config();
  c.cluster.devices = 1;
  c.costs.trace_path = write(two_brick_trace(c, {{1, 2}, {3, 4}, {5, 6}}), "one_device");
  const RunResult r = simulate(c);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.frames[0].device_render_ms[0], 3.0);
  EXPECT_EQ(r.frames[1].device_render_ms[0], 7.0);
  EXPECT_EQ(r.frames[2].device_render_ms[0], 11.0);
  EXPECT_EQ(r.metrics.mean_frame_ms, 7.0);
}

TEST(TraceSource, EachFrameIsScheduledWithThePreviousFramesCosts) {
  // Frame 0: equal estimates, brick 0 to device 0, brick 1 to device 1: loads 1 and 2.
  // Frame 1: estimates 1 and 2: brick 1 first, to device 0 (4 ms); brick 0 to device 1 (3 ms).
  // Frame 2: estimates 3 and 4: brick 1 to device 0 (6 ms), brick 0 to device 1 (5 ms).
  SimConfig c = two_brick_config();
  c.costs.trace_path = write(two_brick_trace(c, {{1, 2}, {3, 4}, {5, 6}}), "previous_frame");
  const RunResult r = simulate(c);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.frames[0].device_render_ms, (std::vector<double>{1, 2}));
  EXPECT_EQ(r.frames[1].device_render_ms, (std::vector<double>{4, 3}));
  EXPECT_EQ(r.frames[2].device_render_ms, (std::vector<double>{6, 5}));
  EXPECT_EQ(r.metrics.mean_max_render_ms, 4.0);
  EXPECT_EQ(r.metrics.mean_min_render_ms, 3.0);
}

TEST(TraceSource, TheSchedulerWeighsJobsBySpeedAndAFastDeviceRendersThemFaster) {
  // Speeds 1 and 3, both bricks cost 3: brick 0 goes to device 1 (load 1 against 3 on device 0), and so does
  // brick 1 (load 2 against 3). Device 1 renders both, 6 cost units, in 2 ms; device 0 idles. A scheduler blind to
  // the speeds would give brick 0 to device 0 (a tie, lowest id) and brick 1 to device 1: {3, 1}.
  SimConfig c = two_brick_config();
  c.effects.device_speeds = true;
  c.cluster.speeds = {1.0, 3.0};
  c.costs.trace_path = write(two_brick_trace(c, {{3, 3}, {3, 3}, {3, 3}}), "speeds");
  const RunResult r = simulate(c);
  ASSERT_EQ(r.frames.size(), 3u);
  for (const FrameRecord& f : r.frames) EXPECT_EQ(f.device_render_ms, (std::vector<double>{0, 2}));
}

// Depth 1: every box the split rule can reach (each brick and its halves along all three axes). Every half of
// brick b costs half_ms[b], every whole brick twice that.
Trace depth_one_trace(const SimConfig& c, std::array<float, 2> half_ms, int frames) {
  return hand_built_trace(c, frames, 1, [&](std::int32_t, const JobBox& j) {
    return half_ms[j.brick.index()] * (j.depth() == 0 ? 2.0f : 1.0f);
  });
}

TEST(TraceSource, EveryFrameSplitsAndMergesByEq2WithBTheLargestCopyCount) {
  // Two devices hold both bricks, so b = 2 and, with r = 0, a = total / (2 · 2²) = total / 8.
  // Frame 0: both estimates are 1 (the initial estimate), a = 0.25: both bricks split. Four halves, estimates 0.5
  //   each, go to devices 0, 1, 0, 1; each device renders a half of each brick: 3.5 + 0.5 = 4 ms.
  // Frame 1: estimates 3.5, 3.5, 0.5, 0.5 (frame 0's costs), total 8, a = 1: brick 1's halves sum to 1 ≤ a and
  //   merge; brick 0's halves stay (3.5 > a, and depth 1 is the deepest). Jobs 3.5, 3.5, 1: devices 0, 1, then 0
  //   (a tie at 3.5): 4.5 and 3.5 ms.
  // Frame 2: the same estimates (brick 1 whole costs 1, not above a = 1): the same frame.
  // With b = 3 (a = 8/18) or b = 2 and four devices counted (a = 0.5), brick 1 would not merge: 4 and 4 ms.
  SimConfig c = two_brick_config();
  c.policy.r_ms = 0;
  c.costs.trace_path = write(depth_one_trace(c, {3.5f, 0.5f}, 3), "eq2");
  const RunResult r = simulate(c);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.frames[0].jobs, 4);
  EXPECT_EQ(r.frames[0].splits, 2);
  EXPECT_EQ(r.frames[0].device_render_ms, (std::vector<double>{4, 4}));
  EXPECT_EQ(r.frames[1].jobs, 3);
  EXPECT_EQ(r.frames[1].merges, 1);
  EXPECT_EQ(r.frames[1].splits, 0);
  EXPECT_EQ(r.frames[1].device_render_ms, (std::vector<double>{4.5, 3.5}));
  EXPECT_EQ(r.frames[2].jobs, 3);
  EXPECT_EQ(r.frames[2].merges, 0);
  EXPECT_EQ(r.frames[2].splits, 0);
  EXPECT_EQ(r.frames[2].device_render_ms, (std::vector<double>{4.5, 3.5}));
}

TEST(TraceSource, AnUploadedBrickCostsTheConstantPlusItsTransfer) {
  // One device holding one brick of the two. It renders its own brick (1 ms) while the other is uploaded:
  // C = 5 ms, then 574,992 bytes at 1 Gb/s (4.599936 ms), then 50 µs of latency; then it renders that one (1 ms).
  SimConfig c = two_brick_config();
  c.cluster.devices = 1;
  c.cluster.memory_mib = {1};
  c.effects.brick_upload = BrickUploadEffect{5.0};
  c.costs.trace_path = write(two_brick_trace(c, {{1, 1}, {1, 1}, {1, 1}}), "upload");
  const RunResult r = simulate(c);
  ASSERT_EQ(r.distribution.bricks_of[0].size(), 1u);
  for (const FrameRecord& f : r.frames) {
    EXPECT_DOUBLE_EQ(f.frame_ms, 5.0 + 4.599936 + 0.05 + 1.0);
    EXPECT_EQ(f.device_render_ms[0], 2.0);
    EXPECT_EQ(f.bytes_moved, 66 * 66 * 66 * 2);
  }
  c.effects.brick_upload.reset();
  EXPECT_THROW((void)simulate(c), std::invalid_argument);
}

TEST(TraceSource, AJobBoxTheTraceLacksIsAnErrorNamingTheBox) {
  SimConfig c = two_brick_config();
  c.policy.r_ms = 0;  // split as soon as a brick exceeds total / (2 · 2²)
  c.costs.trace_path = write(two_brick_trace(c, {{1, 2}, {3, 4}, {5, 6}}, 1), "missing_box");
  try {
    (void)simulate(c);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no cost for job box brick "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("brick 0, levels ("), std::string::npos) << e.what();
  }
}

TEST(TraceSource, ATraceOfAnotherSceneIsRefusedNamingTheField) {
  SimConfig c = two_brick_config();
  c.costs.trace_path = write(two_brick_trace(c, {{1, 2}, {3, 4}, {5, 6}}), "mismatch");
  SimConfig other = c;
  other.scene.fov_y_deg = 45;
  EXPECT_THROW((void)simulate(other), std::invalid_argument);
  try {
    other = c;
    other.camera.frames = 4;
    (void)simulate(other);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("camera.frames:", 0), 0u) << e.what();
  }
  try {
    other = c;
    other.camera.seed = 9;
    (void)simulate(other);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("camera.seed:", 0), 0u) << e.what();
  }
}

TEST(BoxIndex, FindsEveryBoxOfATraceAndNothingElse) {
  Trace t;
  t.boxes = {JobBox{BrickId(0), {0, 0, 0}, {0, 0, 0}}, JobBox{BrickId(0), {1, 0, 0}, {0, 0, 0}},
             JobBox{BrickId(0), {1, 0, 0}, {1, 0, 0}}, JobBox{BrickId(1), {0, 0, 0}, {0, 0, 0}},
             JobBox{BrickId(1), {0, 1, 1}, {0, 1, 0}}};
  t.brick_offset = {0, 3, 5};
  const BoxIndex index(t);
  for (std::size_t i = 0; i < t.boxes.size(); ++i) EXPECT_EQ(index.find(t.boxes[i]), static_cast<std::int32_t>(i));
  EXPECT_EQ(index.find(JobBox{BrickId(1), {0, 1, 1}, {0, 0, 0}}), -1);  // level present, index absent
  EXPECT_EQ(index.find(JobBox{BrickId(0), {0, 1, 0}, {0, 0, 0}}), -1);  // level absent
  EXPECT_EQ(index.find(JobBox{BrickId(0), {1, 0, 0}, {2, 0, 0}}), -1);  // index out of its level
  EXPECT_EQ(index.find(JobBox{BrickId(2), {0, 0, 0}, {0, 0, 0}}), -1);  // brick absent
  t.boxes[4] = t.boxes[3];
  EXPECT_THROW(BoxIndex{t}, std::invalid_argument);  // listed twice
}

}  // namespace
}  // namespace brickyard
