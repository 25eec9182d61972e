// The regime statistics of a trace, on a trace small enough to work out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/trace.hpp"
#include "core/trace_stats.hpp"

namespace brickyard {
namespace {

// Two bricks of 20³ in a 40×20×20 volume. Brick 0 has its whole box and the two halves along x; brick 1 only its
// whole box. Costs per frame: {whole 0, low half, high half, whole 1}.
Trace hand_trace(const std::vector<std::array<float, 4>>& costs) {
  Trace t;
  t.header.volume = {40, 20, 20};
  t.header.brick_size = 20;
  JobBox whole0{BrickId(0)};
  JobBox low{BrickId(0), {1, 0, 0}, {0, 0, 0}};
  JobBox high{BrickId(0), {1, 0, 0}, {1, 0, 0}};
  JobBox whole1{BrickId(1)};
  t.boxes = {whole0, low, high, whole1};
  t.brick_offset = {0, 3, 4};
  t.frames = static_cast<std::int32_t>(costs.size());
  for (const auto& frame : costs) t.cost_ms.insert(t.cost_ms.end(), frame.begin(), frame.end());
  return t;
}

TEST(TraceStats, BrickSpreadAndSplitCostAreThoseWorkedOutByHand) {
  // Frame 0: bricks 1 and 3 ms (mean 2, population sd 1: cv 0.5; cheapest/mean 0.5; costliest/mean 1.5; costliest
  // share 0.75); halves 0.75 + 0.75 of a 1 ms parent: 1.5.
  // Frame 1: bricks 2 and 2 (cv 0, 1, 1, share 0.5); halves 1 + 1.5 of 2: 1.25.
  const Trace t = hand_trace({{1, 0.75f, 0.75f, 3}, {2, 1, 1.5f, 2}});
  const TraceStats s = trace_stats(t);
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.bricks, 2);
  EXPECT_DOUBLE_EQ(s.mean_frame_ms, 4.0);
  EXPECT_DOUBLE_EQ(s.mean_brick_ms, 2.0);
  EXPECT_DOUBLE_EQ(s.brick_cv.mean, 0.25);
  EXPECT_DOUBLE_EQ(s.brick_cv.p95, 0.5);  // nearest rank of two values: the larger
  EXPECT_DOUBLE_EQ(s.brick_cv.median, 0.0);
  EXPECT_DOUBLE_EQ(s.cheapest_over_mean.median, 0.5);
  EXPECT_DOUBLE_EQ(s.costliest_over_mean.p95, 1.5);
  EXPECT_DOUBLE_EQ(s.costliest_share.mean, 0.625);
  ASSERT_EQ(s.split.size(), 1u);
  EXPECT_EQ(s.split[0].depth, 1);
  EXPECT_EQ(s.split[0].halves_over_parent.count, 2);
  EXPECT_DOUBLE_EQ(s.split[0].halves_over_parent.mean, 1.375);
  EXPECT_DOUBLE_EQ(s.split[0].halves_over_parent.p5, 1.25);
}

TEST(TraceStats, AParentOfZeroCostIsLeftOutOfTheSplitRatios) {
  const Trace t = hand_trace({{0, 0.5f, 0.5f, 1}, {2, 1, 1, 2}});
  const TraceStats s = trace_stats(t);
  ASSERT_EQ(s.split.size(), 1u);
  EXPECT_EQ(s.split[0].halves_over_parent.count, 1);
  EXPECT_DOUBLE_EQ(s.split[0].halves_over_parent.median, 1.0);
}

TEST(TraceStats, ATraceWithoutFramesOrWithoutAWholeBrickIsRefused) {
  Trace empty = hand_trace({});
  EXPECT_THROW(trace_stats(empty), std::invalid_argument);
  Trace no_whole = hand_trace({{1, 1, 1, 1}});
  no_whole.boxes.erase(no_whole.boxes.begin());
  no_whole.brick_offset = {0, 2, 3};
  no_whole.cost_ms = {1, 1, 1};
  EXPECT_THROW(trace_stats(no_whole), std::invalid_argument);
}

TEST(Spread, NearestRankQuantilesOfTwentyValues) {
  std::vector<double> v;
  for (int i = 20; i >= 1; --i) v.push_back(i);
  const Spread s = spread_of(v);
  EXPECT_DOUBLE_EQ(s.p5, 1);       // ceil(0.05·20) = 1st value
  EXPECT_DOUBLE_EQ(s.median, 10);  // ceil(0.5·20) = 10th
  EXPECT_DOUBLE_EQ(s.p95, 19);     // ceil(0.95·20) = 19th
  EXPECT_DOUBLE_EQ(s.mean, 10.5);
  EXPECT_THROW(spread_of({}), std::invalid_argument);
}

}  // namespace
}  // namespace brickyard
