#include "core/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace brickyard {
namespace {

// Two-sided 95% quantiles of Student's t from published tables (NIST/SEMATECH e-Handbook of Statistical Methods,
// 1.3.6.7.2, upper 0.025 critical values; R's qt(0.975, df) gives the same digits).
TEST(StudentT, TheTwoSidedNinetyFivePercentQuantileMatchesThePublishedTable) {
  const std::vector<std::pair<int, double>> table{
      {1, 12.706}, {2, 4.303},  {3, 3.182},  {4, 2.776},  {5, 2.571},  {6, 2.447},  {7, 2.365},  {8, 2.306},
      {9, 2.262},  {10, 2.228}, {15, 2.131}, {20, 2.086}, {30, 2.042}, {40, 2.021}, {60, 2.000}, {100, 1.984}};
  for (const auto& [dof, t] : table) EXPECT_NEAR(student_t_quantile(0.95, dof), t, 6e-4) << dof;
}

TEST(StudentT, OtherConfidencesMatchThePublishedTable) {
  EXPECT_NEAR(student_t_quantile(0.90, 5), 2.015, 6e-4);   // upper 0.05
  EXPECT_NEAR(student_t_quantile(0.99, 10), 3.169, 6e-4);  // upper 0.005
  EXPECT_NEAR(student_t_quantile(0.80, 1), 3.078, 6e-4);   // upper 0.10
}

TEST(StudentT, OneDegreeOfFreedomIsTheCauchyDistribution) {
  // P(|T| < 1) = 2 atan(1) / π = 1/2 exactly.
  EXPECT_NEAR(student_t_central_probability(1.0, 1), 0.5, 1e-15);
  // dof 2 has the closed form t / sqrt(2 + t²).
  EXPECT_NEAR(student_t_central_probability(3.0, 2), 3.0 / std::sqrt(11.0), 1e-15);
}

TEST(StudentT, ManyDegreesOfFreedomApproachTheNormalQuantile) {
  // Cornish-Fisher to first order in 1/dof: t = z + (z^3 + z) / (4 dof), z = 1.959964 (the normal's 0.975 quantile);
  // the next term is below 1e-8 at dof = 10000.
  const double z = 1.959963985;
  EXPECT_NEAR(student_t_quantile(0.95, 10000), z + (z * z * z + z) / 40000.0, 1e-6);
}

TEST(StudentT, ArgumentsOutOfRangeAreRefused) {
  EXPECT_THROW((void)student_t_quantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW((void)student_t_quantile(0.95, 0), std::invalid_argument);
  EXPECT_THROW((void)student_t_central_probability(-1.0, 3), std::invalid_argument);
}

TEST(MeanInterval, IsTheMeanPlusMinusTTimesTheStandardError) {
  // 1, 2, 3, 4: mean 2.5, s = sqrt(5/3), t(0.95, 3) = 3.182446 (by hand).
  const std::vector<double> v{1, 2, 3, 4};
  const MeanInterval m = mean_interval(v);
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.half_width, 3.182446 * std::sqrt(5.0 / 3.0) / 2.0, 1e-5);
  EXPECT_EQ(m.count, 4);
}

TEST(MeanInterval, OneValueHasNoSpread) {
  const std::vector<double> v{7};
  const MeanInterval m = mean_interval(v);
  EXPECT_DOUBLE_EQ(m.mean, 7);
  EXPECT_EQ(m.half_width, 0);
}

}  // namespace
}  // namespace brickyard
