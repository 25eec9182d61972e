#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include "core/rng.hpp"

namespace brickyard {
namespace {

TEST(Rng, TheSameSeedGivesTheSameSequence) {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(Rng, DifferentSeedsGiveDifferentSequences) {
  Rng a(1), b(2);
  int equal = 0;
  for (int i = 0; i < 1000; ++i) equal += a.next_u64() == b.next_u64();
  EXPECT_EQ(equal, 0);
}

TEST(Rng, SplitMix64MatchesItsPublishedFirstOutputs) {
  // Reference values of SplitMix64 seeded with 1234567 (Vigna's splitmix64.c).
  std::uint64_t s = 1234567;
  EXPECT_EQ(splitmix64(s), 6457827717110365317ULL);
  EXPECT_EQ(splitmix64(s), 3203168211198807973ULL);
}

TEST(Rng, BelowStaysInRangeAndHitsEveryValueAboutEquallyOften) {
  Rng r(7);
  std::array<int, 6> count{};
  const int n = 60000;
  for (int i = 0; i < n; ++i) {
    const auto v = r.below(6);
    ASSERT_LT(v, 6u);
    ++count[v];
  }
  for (int c : count) EXPECT_NEAR(c, n / 6, 5 * std::sqrt(n / 6.0));
}

TEST(Rng, Uniform01StaysInTheHalfOpenUnitInterval) {
  Rng r(9);
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = r.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);
}

TEST(Rng, NormalHasZeroMeanAndUnitVariance) {
  Rng r(11);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
}

TEST(Shuffle, IsAPermutationAndDeterministicInTheSeed) {
  std::vector<int> a(100), b(100);
  std::iota(a.begin(), a.end(), 0);
  b = a;
  Rng r1(5), r2(5);
  shuffle(std::span<int>(a), r1);
  shuffle(std::span<int>(b), r2);
  EXPECT_EQ(a, b);
  std::vector<int> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 100; ++i) EXPECT_EQ(sorted[i], i);
  int fixed = 0;
  for (int i = 0; i < 100; ++i) fixed += a[i] == i;
  EXPECT_LT(fixed, 10);
}

TEST(Shuffle, PutsEveryElementInEveryPlaceAboutEquallyOften) {
  Rng r(3);
  std::array<std::array<int, 4>, 4> where{};
  const int n = 40000;
  for (int t = 0; t < n; ++t) {
    std::array<int, 4> v{0, 1, 2, 3};
    shuffle(std::span<int>(v), r);
    for (int p = 0; p < 4; ++p) ++where[v[p]][p];
  }
  for (auto& row : where)
    for (int c : row) EXPECT_NEAR(c, n / 4, 5 * std::sqrt(n / 4.0));
}

}  // namespace
}  // namespace brickyard
