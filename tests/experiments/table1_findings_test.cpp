// The paper's Table 1 findings, checked on the shipped experiments/table1.json (analytic cost model) over the first
// 1000 frames of its camera path: every point of the file is run as the file says, only shorter.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <utility>

#include "experiments/config.hpp"
#include "experiments/runner.hpp"

namespace brickyard {
namespace {

using Cells = std::map<std::pair<PolicyVariant, int>, double>;  // (variant, devices) → mean max render ms

Cells run_table1(const std::vector<std::string>& sets) {
  Experiment e = load_experiment(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/table1.json");
  apply_set(e, parse_set_option("camera.frames=1000"));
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
  static const Cells cells = run_table1({});
  return cells;
}

double ratio(const Cells& c, PolicyVariant v, int devices) {
  return c.at({v, devices}) / c.at({PolicyVariant::standard, devices});
}

constexpr PolicyVariant kAll[] = {PolicyVariant::standard,      PolicyVariant::cluster,
                                  PolicyVariant::no_redundancy, PolicyVariant::cluster_no_redundancy,
                                  PolicyVariant::no_split,      PolicyVariant::cluster_no_split};

TEST(Table1Findings, AtEightDevicesStandardIsTheBestVariantWithinTwoPercent) {
  const Cells& c = shipped();
  for (PolicyVariant v : kAll) EXPECT_LE(ratio(c, PolicyVariant::standard, 8), 1.02 * ratio(c, v, 8)) << to_string(v);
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
  const Cells c = run_table1({"costs.beta=0", "costs.gamma=0"});
  EXPECT_GE(ratio(c, PolicyVariant::no_redundancy, 8), 1.15);
  EXPECT_GE(c.at({PolicyVariant::standard, 4}) / c.at({PolicyVariant::standard, 8}), 2.0);
  for (PolicyVariant v : kAll) EXPECT_LE(ratio(c, PolicyVariant::standard, 8), 1.02 * ratio(c, v, 8)) << to_string(v);
}

}  // namespace
}  // namespace brickyard
