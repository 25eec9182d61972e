// The Table 1 comparison's arithmetic, on made-up results whose ratios are known by hand.
#include <gtest/gtest.h>

#include <sstream>

#include "experiments/table1.hpp"

namespace brickyard {
namespace {

struct Cell {
  PolicyVariant variant;
  int devices;
  double ms;
};

// Points and finished results with the given mean_max_render_ms.
void make(const std::vector<Cell>& cells, std::vector<Point>& points, std::vector<PointResult>& results) {
  for (const Cell& c : cells) {
    Point p{Json::object(), SimConfig{}, {}, {}};
    p.config.policy.variant = c.variant;
    p.config.cluster.devices = c.devices;
    points.push_back(std::move(p));
    PointResult r;
    r.finished = true;
    r.result.metrics.mean_max_render_ms = c.ms;
    results.push_back(std::move(r));
  }
}

const Json* row_of(const Json& comparison, std::string_view variant, int devices) {
  for (const auto& row : comparison["rows"]) {
    if (row["variant"].get<std::string>() == variant && row["devices"] == devices) return &row;
  }
  return nullptr;
}

TEST(Table1Comparison, OurRatiosAreToStandardAtTheSameDeviceCount) {
  std::vector<Point> points;
  std::vector<PointResult> results;
  make({{PolicyVariant::standard, 8, 50},
        {PolicyVariant::no_redundancy, 8, 75},
        {PolicyVariant::standard, 4, 100},
        {PolicyVariant::no_redundancy, 4, 110}},
       points, results);
  const Json c = compare_table1(points, results);
  ASSERT_NE(row_of(c, "no-redundancy", 8), nullptr);
  EXPECT_DOUBLE_EQ((*row_of(c, "no-redundancy", 8))["ours_ratio"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ((*row_of(c, "no-redundancy", 4))["ours_ratio"].get<double>(), 1.1);
  EXPECT_DOUBLE_EQ((*row_of(c, "no-redundancy", 8))["paper_ratio"].get<double>(), 74.6 / 55.5);
  EXPECT_DOUBLE_EQ((*row_of(c, "standard", 4))["paper_ms"].get<double>(), 122.9);
  // Mean over the two non-Standard cells of |ours − paper| / paper.
  const double e8 = std::abs(1.5 - 74.6 / 55.5) / (74.6 / 55.5);
  const double e4 = std::abs(1.1 - 122.6 / 122.9) / (122.6 / 122.9);
  EXPECT_DOUBLE_EQ(c["mean_relative_error_of_ratios"].get<double>(), (e8 + e4) / 2);
  EXPECT_EQ(c["cells_compared"], 2);
}

TEST(Table1Comparison, ThePapersOwnNumbersGiveZeroError) {
  std::vector<Cell> cells;
  for (const auto& row : table1_paper()) {
    cells.push_back({row.variant, 8, row.paper_ms_8});
    cells.push_back({row.variant, 4, row.paper_ms_4});
  }
  std::vector<Point> points;
  std::vector<PointResult> results;
  make(cells, points, results);
  const Json c = compare_table1(points, results);
  EXPECT_EQ(c["rows"].size(), 12u);
  EXPECT_EQ(c["cells_compared"], 10);
  EXPECT_NEAR(c["mean_relative_error_of_ratios"].get<double>(), 0.0, 1e-15);
}

TEST(Table1Comparison, PointsOfOneCellAreAveragedAndUnfinishedPointsIgnored) {
  std::vector<Point> points;
  std::vector<PointResult> results;
  make({{PolicyVariant::standard, 8, 40},
        {PolicyVariant::standard, 8, 60},
        {PolicyVariant::cluster, 8, 66},
        {PolicyVariant::cluster, 8, 1000}},
       points, results);
  results[3].finished = false;
  const Json c = compare_table1(points, results);
  EXPECT_DOUBLE_EQ((*row_of(c, "standard", 8))["ours_ms"].get<double>(), 50);
  EXPECT_EQ((*row_of(c, "standard", 8))["points"], 2);
  EXPECT_DOUBLE_EQ((*row_of(c, "cluster", 8))["ours_ratio"].get<double>(), 66.0 / 50);
}

TEST(Table1Comparison, WithoutAStandardPointThereIsNoRatioAndNoError) {
  std::vector<Point> points;
  std::vector<PointResult> results;
  make({{PolicyVariant::cluster, 4, 70}, {PolicyVariant::standard, 6, 50}}, points, results);
  const Json c = compare_table1(points, results);
  ASSERT_EQ(c["rows"].size(), 1u) << "6 devices is not a column of Table 1";
  EXPECT_TRUE(c["rows"][0]["ours_ratio"].is_null());
  EXPECT_TRUE(c["mean_relative_error_of_ratios"].is_null());
  std::ostringstream text;
  print_table1(c, text);
  EXPECT_NE(text.str().find("Brick Cluster"), std::string::npos);
}

}  // namespace
}  // namespace brickyard
