// The paper's Table 1 findings, checked on the shipped experiments/table1.json (the analytic cost model's gtx285
// preset, which the file selects) over the first 1000 frames of its camera path: every point of the file is run as
// the file says, only shorter.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <utility>

#include "core/trace.hpp"
#include "experiments/config.hpp"
#include "experiments/runner.hpp"

namespace brickyard {
namespace {

using Cells = std::map<std::pair<PolicyVariant, int>, double>;  // (variant, devices) → mean max render ms

Cells run_table1(const std::vector<std::string>& sets, const char* file = "table1.json") {
  Experiment e = load_experiment(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/" + file);
  for (const auto& s : sets) apply_set(e, parse_set_option(s));
  const std::vector<Point> points = expand_points(e);
  RunnerOptions options;
  options.threads = 2;
  const std::vector<PointResult> results = run_points(points, options);
  Cells cells;
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_TRUE(results[i].finished);
    cells[{points[i].config.policy.variant, points[i].config.cluster.devices}] =
        results[i].result.metrics.mean_max_render_ms;
  }
  EXPECT_EQ(cells.size(), 12u) << "table1.json must cross 6 variants with 8 and 4 devices";
  return cells;
}

const Cells& shipped() {
  static const Cells cells = run_table1({"camera.frames=1000"});
  return cells;
}

double ratio(const Cells& c, PolicyVariant v, int devices) {
  return c.at({v, devices}) / c.at({PolicyVariant::standard, devices});
}

constexpr PolicyVariant kAll[] = {PolicyVariant::standard,      PolicyVariant::cluster,
                                  PolicyVariant::no_redundancy, PolicyVariant::cluster_no_redundancy,
                                  PolicyVariant::no_split,      PolicyVariant::cluster_no_split};

// The paper's "Standard is the best variant at 8 devices" holds here only in part, and the tests say which part.
// Redundancy is what pays: Standard is faster than both variants without it. Job splitting barely pays with the
// model's uniform brick costs: Standard's ~106 jobs a frame against No Job Split's 27 add per-job and per-ray
// overheads that eat what the finer balancing wins (on 2026-12-20, 1000 frames: Standard 61.89 ms, No Job Split
// 61.50 ms, Brick Cluster 62.19 ms). So which of them is fastest is not asserted, only that Standard is within 2% of
// the fastest variant.
TEST(Table1Findings, AtEightDevicesStandardIsWithinTwoPercentOfTheFastestVariant) {
  const Cells& c = shipped();
  for (PolicyVariant v : kAll) EXPECT_LE(ratio(c, PolicyVariant::standard, 8), 1.02 * ratio(c, v, 8)) << to_string(v);
}

TEST(Table1Findings, AtEightDevicesStandardIsFasterThanBothVariantsWithoutRedundancy) {
  const Cells& c = shipped();
  EXPECT_GT(ratio(c, PolicyVariant::no_redundancy, 8), 1.0);
  EXPECT_GT(ratio(c, PolicyVariant::cluster_no_redundancy, 8), 1.0);
}

TEST(Table1Findings, AtEightDevicesBrickClusterAndNoRedundancyIsTheSlowest) {
  const Cells& c = shipped();
  for (PolicyVariant v : kAll) {
    if (v != PolicyVariant::cluster_no_redundancy) {
      EXPECT_GT(c.at({PolicyVariant::cluster_no_redundancy, 8}), c.at({v, 8})) << to_string(v);
    }
  }
}

TEST(Table1Findings, AtFourDevicesNoRedundancyAndNoJobSplitAreWithinFivePercentOfStandard) {
  const Cells& c = shipped();
  EXPECT_NEAR(ratio(c, PolicyVariant::no_redundancy, 4), 1.0, 0.05);
  EXPECT_NEAR(ratio(c, PolicyVariant::no_split, 4), 1.0, 0.05);
}

TEST(Table1Findings, BrickClusteringHurtsMoreAtFourDevicesThanAtEight) {
  // The paper: "the negative effect of brick clustering is worse with few than with many nodes".
  const Cells& c = shipped();
  EXPECT_GT(ratio(c, PolicyVariant::cluster, 4), ratio(c, PolicyVariant::cluster, 8));
  EXPECT_GT(ratio(c, PolicyVariant::cluster_no_split, 4), 1.0);
}

// Two findings do not reproduce with the shipped model: at 8 devices No Redundancy is only about 8% slower than
// Standard (the paper: 34%, the issue asks >= 15%), and Standard speeds up about 1.97x from 4 to 8 devices (the
// paper: 2.21x, the issue asks >= 2.0x). The reason is the model's per-job and per-ray overheads (gamma, beta):
// Standard renders about 105 jobs per frame at 8 devices against 27 whole bricks, about 7% more work, which eats
// most of what its finer balancing wins. These two tests pin that explanation in both directions: with the shipped
// overheads the findings miss, and with the overheads at zero (samples only) the same file reproduces them.
TEST(Table1Findings, WithTheShippedOverheadsNoRedundancyIsLessThanFifteenPercentSlowerAndScalingIsBelowTwo) {
  const Cells& c = shipped();
  EXPECT_LT(ratio(c, PolicyVariant::no_redundancy, 8), 1.15);
  EXPECT_LT(c.at({PolicyVariant::standard, 4}) / c.at({PolicyVariant::standard, 8}), 2.0);
}

TEST(Table1Findings, WithoutPerJobAndPerRayOverheadsNoRedundancyIsFifteenPercentSlowerAndStandardScalesSuperLinearly) {
  const Cells c = run_table1({"camera.frames=1000", "costs.beta=0", "costs.gamma=0"});
  EXPECT_GE(ratio(c, PolicyVariant::no_redundancy, 8), 1.15);
  EXPECT_GE(c.at({PolicyVariant::standard, 4}) / c.at({PolicyVariant::standard, 8}), 2.0);
  for (PolicyVariant v : kAll) EXPECT_LE(ratio(c, PolicyVariant::standard, 8), 1.02 * ratio(c, v, 8)) << to_string(v);
}

// The same findings with job costs measured by the CUDA raycaster (data/trace-352.bytrace, NVIDIA H100, the whole
// 5000-frame path): experiments/table1-trace.json as shipped.
const Cells& measured() {
  static const Cells cells = run_table1({}, "table1-trace.json");
  return cells;
}

TEST(Table1TraceFindings, AtEightDevicesStandardIsWithinTwoPercentOfTheFastestVariant) {
  const Cells& c = measured();
  for (PolicyVariant v : kAll) EXPECT_LE(ratio(c, PolicyVariant::standard, 8), 1.02 * ratio(c, v, 8)) << to_string(v);
}

TEST(Table1TraceFindings, AtEightDevicesBrickClusterAndNoRedundancyIsTheSlowest) {
  const Cells& c = measured();
  for (PolicyVariant v : kAll) {
    if (v != PolicyVariant::cluster_no_redundancy) {
      EXPECT_GT(c.at({PolicyVariant::cluster_no_redundancy, 8}), c.at({v, 8})) << to_string(v);
    }
  }
}

TEST(Table1TraceFindings, AtFourDevicesNoRedundancyAndNoJobSplitAreWithinFivePercentOfStandard) {
  const Cells& c = measured();
  EXPECT_NEAR(ratio(c, PolicyVariant::no_redundancy, 4), 1.0, 0.05);
  EXPECT_NEAR(ratio(c, PolicyVariant::no_split, 4), 1.0, 0.05);
}

// Fig. 8: the previous frame's measured render time predicts the next frame's "within a few percent".
TEST(Table1TraceFindings, ThePreviousFramePredictsTheNextFramesTotalWithinAFewPercent) {
  const Trace t = read_trace(std::string(BRICKYARD_SOURCE_DIR) + "/data/trace-352.bytrace");
  std::vector<double> change;
  double previous = 0;
  for (std::int32_t f = 0; f < t.frames; ++f) {
    double total = 0;  // whole bricks: the first box of every brick is the brick itself
    for (std::size_t b = 0; b + 1 < t.brick_offset.size(); ++b)
      total += t.cost(f, static_cast<std::size_t>(t.brick_offset[b]));
    if (f > 0) change.push_back(std::abs(total / previous - 1));
    previous = total;
  }
  std::sort(change.begin(), change.end());
  EXPECT_LT(change[change.size() / 2], 0.02);
  EXPECT_LT(change[change.size() * 95 / 100], 0.05);
}

}  // namespace
}  // namespace brickyard
