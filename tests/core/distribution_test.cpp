#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "core/distribution.hpp"

namespace brickyard {
namespace {

// A grid of nx × ny × nz bricks of one voxel each.
BrickGrid grid_of(int nx, int ny, int nz) { return BrickGrid({nx, ny, nz}, 1); }

// The paper's setup: a 1024³ volume in 352³ bricks, 3 × 3 × 3 = 27 bricks.
BrickGrid paper_grid() { return BrickGrid({1024, 1024, 1024}, 352); }

std::size_t overlap(const std::vector<BrickId>& a, const std::vector<BrickId>& b) {
  std::vector<BrickId> both;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
  return both.size();
}

// Smallest grid distance between two bricks of one device (infinity below two bricks), computed directly.
double min_distance(const BrickGrid& grid, const std::vector<BrickId>& bricks) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < bricks.size(); ++i) {
    for (std::size_t j = i + 1; j < bricks.size(); ++j) best = std::min(best, grid.grid_distance(bricks[i], bricks[j]));
  }
  return best;
}

double total_quality(const BrickGrid& grid, const Distribution& dist) {
  double q = 0;
  for (const auto& list : dist.bricks_of) q += device_quality(grid, list);
  return q;
}

void expect_well_formed(const Distribution& dist, int brick_count) {
  for (const auto& list : dist.bricks_of) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      ASSERT_GE(list[i].value(), 0);
      ASSERT_LT(list[i].value(), brick_count);
      if (i > 0) {
        ASSERT_LT(list[i - 1], list[i]) << "sorted, no duplicates";
      }
    }
  }
}

std::vector<std::size_t> sizes(const Distribution& dist) {
  std::vector<std::size_t> n;
  for (const auto& list : dist.bricks_of) n.push_back(list.size());
  return n;
}

// ---------------------------------------------------------------------------------------------------------------
// Variant names

TEST(DistributionVariant, NamesRoundTrip) {
  for (auto v : {DistributionVariant::standard, DistributionVariant::cluster, DistributionVariant::no_redundancy,
                 DistributionVariant::cluster_no_redundancy}) {
    EXPECT_EQ(parse_distribution_variant(to_string(v)), v);
  }
  EXPECT_EQ(to_string(DistributionVariant::cluster_no_redundancy), "cluster-no-redundancy");
  EXPECT_TRUE(is_redundant(DistributionVariant::cluster));
  EXPECT_FALSE(is_redundant(DistributionVariant::no_redundancy));
  EXPECT_TRUE(is_clustered(DistributionVariant::cluster_no_redundancy));
  EXPECT_FALSE(is_clustered(DistributionVariant::standard));
}

TEST(DistributionVariant, AnUnknownNameIsAnErrorListingTheValidOnes) {
  try {
    (void)parse_distribution_variant("no_redundancy");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    for (const char* name : {"standard", "cluster", "no-redundancy", "cluster-no-redundancy", "'no_redundancy'"}) {
      EXPECT_NE(what.find(name), std::string::npos) << what;
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Listing 1: criteria (a) and (b) of Sec. 4 over device counts, capacities and seeds

enum class CapacityKind { one, one_copy, three_copies, all_bricks, all_but_one, mixed };

std::vector<int> capacities(CapacityKind kind, int devices, int bricks, std::uint64_t seed) {
  std::vector<int> cap(static_cast<std::size_t>(devices));
  Rng rng(seed * 7919 + 17);
  for (int& c : cap) {
    switch (kind) {
      case CapacityKind::one:
        c = 1;
        break;
      case CapacityKind::one_copy:
        c = std::max(1, bricks / devices);
        break;
      case CapacityKind::three_copies:
        c = std::max(1, 3 * bricks / devices);
        break;
      case CapacityKind::all_bricks:
        c = bricks + 5;
        break;
      case CapacityKind::all_but_one:
        c = std::max(1, bricks - 1);
        break;
      case CapacityKind::mixed:
        c = static_cast<int>(rng.below(static_cast<std::uint64_t>(bricks) + 2));
        break;
    }
  }
  return cap;
}

// Devices and a capacity kind; each test runs several brick counts and seeds.
class InitialDistribution : public ::testing::TestWithParam<std::tuple<int, CapacityKind>> {
 protected:
  // Calls f(devices, bricks, capacities, seed) for each case.
  template <class F>
  void for_each_case(F f) {
    const auto [devices, kind] = GetParam();
    for (int bricks : {1, 7, 27, 64}) {
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        SCOPED_TRACE(::testing::Message() << bricks << " bricks, seed " << seed);
        f(devices, bricks, capacities(kind, devices, bricks, seed), seed);
      }
    }
  }
};

TEST_P(InitialDistribution, EveryDeviceHoldsAsManyBricksAsItsCapacityAllows) {  // criterion (a)
  for_each_case([](int devices, int bricks, const std::vector<int>& cap, std::uint64_t seed) {
    for (bool redundancy : {true, false}) {
      Rng rng(seed);
      const Distribution dist = initial_distribution(bricks, cap, redundancy, rng);
      ASSERT_EQ(dist.device_count(), devices);
      expect_well_formed(dist, bricks);
      if (redundancy) {
        for (int d = 0; d < devices; ++d) {
          EXPECT_EQ(static_cast<int>(dist.bricks_of[d].size()), std::min(cap[d], bricks)) << "device " << d;
        }
      } else {
        // Each brick once: devices fill up to their capacity or until the bricks run out.
        const auto copies = copies_per_brick(dist, bricks);
        const int placed = std::accumulate(copies.begin(), copies.end(), 0);
        const int room = std::accumulate(cap.begin(), cap.end(), 0);
        EXPECT_EQ(placed, std::min(room, bricks));
        EXPECT_LE(max_copies(dist, bricks), 1);
      }
    }
  });
}

TEST_P(InitialDistribution, CopyCountsDifferByAtMostOne) {  // criterion (b)
  for_each_case([](int, int bricks, const std::vector<int>& cap, std::uint64_t seed) {
    Rng rng(seed);
    const auto copies = copies_per_brick(initial_distribution(bricks, cap, true, rng), bricks);
    const auto [lo, hi] = std::minmax_element(copies.begin(), copies.end());
    EXPECT_LE(*hi - *lo, 1);
  });
}

TEST_P(InitialDistribution, WithoutRedundancyBricksSpreadAsEvenlyAsCapacitiesAllow) {
  for_each_case([](int devices, int bricks, const std::vector<int>& cap, std::uint64_t seed) {
    Rng rng(seed);
    const Distribution dist = initial_distribution(bricks, cap, false, rng);
    // Water filling: a device two or more bricks short of another is full.
    for (int d = 0; d < devices; ++d) {
      for (int e = 0; e < devices; ++e) {
        if (dist.bricks_of[d].size() + 1 < dist.bricks_of[e].size()) {
          EXPECT_EQ(static_cast<int>(dist.bricks_of[d].size()), cap[d]) << "device " << d << " vs " << e;
        }
      }
    }
  });
}

INSTANTIATE_TEST_SUITE_P(DevicesCapacities, InitialDistribution,
                         ::testing::Combine(::testing::Range(1, 17),
                                            ::testing::Values(CapacityKind::one, CapacityKind::one_copy,
                                                              CapacityKind::three_copies, CapacityKind::all_bricks,
                                                              CapacityKind::all_but_one, CapacityKind::mixed)));

TEST(InitialDistribution, SpreadsTwentySevenBricksOverFourDevicesOfTenAsSevenSevenSevenSix) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    const std::vector<int> cap(4, 10);
    auto n = sizes(initial_distribution(27, cap, false, rng));
    std::sort(n.begin(), n.end());
    EXPECT_EQ(n, (std::vector<std::size_t>{6, 7, 7, 7})) << "seed " << seed;
  }
}

TEST(InitialDistribution, NoTwoDevicesShareMuchMoreThanRandomSubsetsWould) {  // criterion (c)
  // Were each device's c bricks an independent uniform c-subset of the B bricks, the overlap X of two devices
  // would be hypergeometric with mean c²/B, and Hoeffding's bound (which holds for sampling without replacement)
  // gives P(X >= c²/B + t) <= exp(-2t²/c). With t = 3.2·sqrt(c) that is below 1.3e-9 per pair; this test looks at
  // 8160 pairs, so a fair distribution fails it with probability below 1.1e-5 (the round robin spreads bricks
  // more evenly than independent subsets, which only lowers overlaps). A distribution that hands one device's
  // bricks to the next (overlap c) fails it for every c below.
  const int bricks = 512;
  int pairs = 0;
  for (int c : {32, 64, 128}) {
    for (int devices = 2; devices <= 16; ++devices) {
      for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        Rng rng(seed);
        const Distribution dist = initial_distribution(bricks, std::vector<int>(devices, c), true, rng);
        const double bound = double(c) * c / bricks + 3.2 * std::sqrt(double(c));
        for (int d = 0; d < devices; ++d) {
          for (int e = d + 1; e < devices; ++e, ++pairs) {
            EXPECT_LE(overlap(dist.bricks_of[d], dist.bricks_of[e]), bound)
                << "c " << c << " devices " << d << ", " << e;
          }
        }
      }
    }
  }
  EXPECT_EQ(pairs, 8160);
}

TEST(InitialDistribution, EveryBrickIsAboutEquallyLikelyOnEveryDevice) {
  // Fairness of Listing 1: over many seeds, device 0 holds each brick with probability capacity / bricks.
  const int bricks = 27, seeds = 4000;
  std::vector<int> hits(bricks, 0);
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    Rng rng(seed);
    const Distribution dist = initial_distribution(bricks, std::vector<int>{10, 10, 10, 10}, true, rng);
    for (BrickId b : dist.bricks_of[0]) ++hits[b.index()];
  }
  const double p = 10.0 / bricks, sigma = std::sqrt(seeds * p * (1 - p));
  for (int b = 0; b < bricks; ++b) EXPECT_NEAR(hits[b], seeds * p, 5 * sigma) << "brick " << b;
}

TEST(InitialDistribution, RejectsANegativeCapacityOrBrickCount) {
  Rng rng(1);
  EXPECT_THROW((void)initial_distribution(5, std::vector<int>{3, -1}, true, rng), std::invalid_argument);
  EXPECT_THROW((void)initial_distribution(-1, std::vector<int>{3}, true, rng), std::invalid_argument);
}

TEST(InitialDistribution, HandlesNoBricksAndNoDevices) {
  Rng rng(1);
  EXPECT_EQ(sizes(initial_distribution(0, std::vector<int>{3, 3}, true, rng)), (std::vector<std::size_t>{0, 0}));
  EXPECT_EQ(initial_distribution(5, std::vector<int>{}, true, rng).device_count(), 0);
  EXPECT_EQ(sizes(initial_distribution(5, std::vector<int>{0, 2}, true, rng)), (std::vector<std::size_t>{0, 2}));
}

// ---------------------------------------------------------------------------------------------------------------
// Eq. 1

TEST(DeviceQuality, SumsTheRootOfEveryOrderedPairsDistance) {
  const BrickGrid grid = grid_of(3, 2, 2);
  const BrickId a = grid.id({0, 0, 0}), b = grid.id({1, 0, 0}), c = grid.id({2, 0, 0}), d = grid.id({0, 1, 0});
  EXPECT_DOUBLE_EQ(device_quality(grid, std::vector<BrickId>{a, b}), 2.0);  // (a,b) and (b,a), distance 1
  // Distances 1, 2 and 1: 2·(1 + sqrt(2) + 1).
  EXPECT_DOUBLE_EQ(device_quality(grid, std::vector<BrickId>{a, b, c}), 2 * (2 + std::sqrt(2.0)));
  // a-b 1, a-d 1, b-d sqrt(2): 2·(1 + 1 + 2^(1/4)).
  EXPECT_DOUBLE_EQ(device_quality(grid, std::vector<BrickId>{a, b, d}), 2 * (2 + std::pow(2.0, 0.25)));
  EXPECT_DOUBLE_EQ(device_quality(grid, std::vector<BrickId>{a}), 0.0);
  EXPECT_DOUBLE_EQ(device_quality(grid, std::vector<BrickId>{}), 0.0);
}

TEST(DeviceQuality, RejectsABrickOutsideTheGrid) {
  EXPECT_THROW((void)device_quality(grid_of(2, 2, 2), std::vector<BrickId>{BrickId(8)}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------------------------
// QualityTracker: the incremental bookkeeping

class QualityTrackerShapes : public ::testing::TestWithParam<std::array<int, 3>> {};

TEST_P(QualityTrackerShapes, StaysEqualToAFullRecomputationAfterManyRandomSwaps) {
  const auto [nx, ny, nz] = GetParam();
  const BrickGrid grid = grid_of(nx, ny, nz);
  const int devices = 6;
  Rng rng(42);
  const auto cap = std::vector<int>(devices, std::max(2, grid.brick_count() / 3));
  QualityTracker tracker(grid, initial_distribution(grid.brick_count(), cap, true, rng));
  int applied = 0;
  double worst = 0;
  while (applied < 100000) {
    const DeviceId d0(static_cast<int>(rng.below(devices))), d1(static_cast<int>(rng.below(devices)));
    if (d0 == d1) continue;
    const auto& list0 = tracker.distribution().bricks_of[d0.index()];
    const auto& list1 = tracker.distribution().bricks_of[d1.index()];
    const BrickId b0 = list0[rng.below(list0.size())], b1 = list1[rng.below(list1.size())];
    if (tracker.holds(d1, b0) || tracker.holds(d0, b1)) continue;
    const double predicted = tracker.swap_delta(d0, b0, d1, b1);
    const double before = tracker.quality(d0) + tracker.quality(d1);
    tracker.swap(d0, b0, d1, b1);
    ++applied;
    if (applied % 5000 == 0) {
      // The predicted change against two full recomputations of Eq. 1.
      auto l0 = tracker.distribution().bricks_of[d0.index()];
      auto l1 = tracker.distribution().bricks_of[d1.index()];
      const double actual = device_quality(grid, l0) + device_quality(grid, l1) - before;
      EXPECT_NEAR(predicted, actual, 1e-12 * before);
    }
  }
  for (int d = 0; d < devices; ++d) {
    const DeviceId id(d);
    const double full = device_quality(grid, tracker.distribution().bricks_of[d]);
    worst = std::max(worst, std::abs(tracker.quality(id) - full) / full);
  }
  EXPECT_LE(worst, 1e-12);
  EXPECT_NEAR(tracker.total_quality(), total_quality(grid, tracker.distribution()), 1e-12 * tracker.total_quality());
  expect_well_formed(tracker.distribution(), grid.brick_count());
  EXPECT_EQ(sizes(tracker.distribution()), std::vector<std::size_t>(devices, static_cast<std::size_t>(cap[0])));
}

TEST_P(QualityTrackerShapes, TermsAreTheRootOfTheGridDistance) {
  const auto [nx, ny, nz] = GetParam();
  const BrickGrid grid = grid_of(nx, ny, nz);
  const QualityTracker tracker(grid, Distribution{{{BrickId(0)}}});
  for (int a = 0; a < grid.brick_count(); a += 3) {
    for (int b = 0; b < grid.brick_count(); b += 5) {
      const double expected = std::sqrt(grid.grid_distance(BrickId(a), BrickId(b)));
      EXPECT_NEAR(tracker.term(BrickId(a), BrickId(b)), expected, 1e-13 * std::max(1.0, expected));
    }
  }
}

TEST_P(QualityTrackerShapes, BestSwapIsTheBestOfAllValidSwapsWithTiesToTheSmallestPair) {
  const auto [nx, ny, nz] = GetParam();
  const BrickGrid grid = grid_of(nx, ny, nz);
  const int devices = 5;
  for (Objective objective : {Objective::spread, Objective::cluster}) {
    Rng rng(7);
    const auto cap = std::vector<int>(devices, std::clamp(grid.brick_count() / 3, 2, 80));
    QualityTracker tracker(grid, initial_distribution(grid.brick_count(), cap, true, rng));
    // Walk the tracker towards the optimum, checking each best swap against brute force on the way: the keys
    // shrink as it converges, so both the early wide searches and the late local ones are covered.
    for (int step = 0; step < 60; ++step) {
      const DeviceId d0(step % devices), d1((step / devices + step + 1) % devices);
      if (d0 == d1) continue;
      double best_gain = 1e-12 * (tracker.quality(d0) + tracker.quality(d1));
      std::optional<std::pair<BrickId, BrickId>> best;
      for (BrickId b0 : tracker.distribution().bricks_of[d0.index()]) {
        for (BrickId b1 : tracker.distribution().bricks_of[d1.index()]) {
          if (tracker.holds(d1, b0) || tracker.holds(d0, b1)) continue;
          const double delta = tracker.swap_delta(d0, b0, d1, b1);
          const double gain = objective == Objective::spread ? delta : -delta;
          if (gain > best_gain || (best && gain == best_gain && std::pair(b0, b1) < *best)) {
            best_gain = gain;
            best = std::pair(b0, b1);
          }
        }
      }
      std::int64_t work = 0;
      const auto found = tracker.best_swap(d0, d1, objective, 1e-12, work);
      ASSERT_EQ(found.has_value(), best.has_value()) << "step " << step;
      if (!found) continue;
      EXPECT_EQ(found->b0, best->first);
      EXPECT_EQ(found->b1, best->second);
      EXPECT_DOUBLE_EQ(found->gain, best_gain);
      tracker.swap(d0, found->b0, d1, found->b1);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(GridShapes, QualityTrackerShapes,
                         ::testing::Values(std::array<int, 3>{3, 3, 3}, std::array<int, 3>{4, 4, 4},
                                           std::array<int, 3>{7, 3, 2}, std::array<int, 3>{2, 5, 9},
                                           std::array<int, 3>{70, 1, 1}, std::array<int, 3>{1, 1, 40},
                                           std::array<int, 3>{9, 9, 9}));

TEST(QualityTracker, RejectsAnInvalidSwap) {
  const BrickGrid grid = grid_of(2, 2, 1);
  QualityTracker tracker(grid, Distribution{{{BrickId(0), BrickId(1)}, {BrickId(1), BrickId(2)}}});
  EXPECT_THROW((void)tracker.swap_delta(DeviceId(0), BrickId(0), DeviceId(1), BrickId(1)), std::invalid_argument);
  EXPECT_THROW(tracker.swap(DeviceId(0), BrickId(3), DeviceId(1), BrickId(2)), std::invalid_argument);
  EXPECT_THROW(tracker.swap(DeviceId(0), BrickId(0), DeviceId(0), BrickId(1)), std::invalid_argument);
  EXPECT_NO_THROW(tracker.swap(DeviceId(0), BrickId(0), DeviceId(1), BrickId(2)));
  EXPECT_EQ(tracker.distribution().bricks_of[0], (std::vector<BrickId>{BrickId(1), BrickId(2)}));
  EXPECT_EQ(tracker.distribution().bricks_of[1], (std::vector<BrickId>{BrickId(0), BrickId(1)}));
}

TEST(QualityTracker, RejectsAnUnsortedOrOutOfGridDistribution) {
  const BrickGrid grid = grid_of(2, 2, 1);
  EXPECT_THROW(QualityTracker(grid, Distribution{{{BrickId(1), BrickId(0)}}}), std::invalid_argument);
  EXPECT_THROW(QualityTracker(grid, Distribution{{{BrickId(1), BrickId(1)}}}), std::invalid_argument);
  EXPECT_THROW(QualityTracker(grid, Distribution{{{BrickId(4)}}}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------------------------
// Listing 2: criterion (d), termination, variants

class Optimization : public ::testing::TestWithParam<int> {};  // devices; each test runs two seeds

TEST_P(Optimization, RaisesTheMinimumBrickDistanceOnAverage) {  // criterion (d)
  // Eq. 1 rewards many uniform distances, which keeps bricks apart when a device holds a small share of the grid
  // (here 1/32). At the paper's density (10 of 27) it hardly moves the minimum: see PaperSetup below.
  const int devices = GetParam();
  for (std::uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const BrickGrid grid = grid_of(8, 8, 8);
    Rng rng(seed);
    Distribution dist = initial_distribution(grid.brick_count(), std::vector<int>(devices, 16), true, rng);
    const Distribution before = dist;
    EXPECT_TRUE(optimize_distribution(grid, dist, Objective::spread).converged);
    double min_before = 0, min_after = 0;
    for (int d = 0; d < devices; ++d) {
      min_before += min_distance(grid, before.bricks_of[d]) / devices;
      min_after += min_distance(grid, dist.bricks_of[d]) / devices;
    }
    EXPECT_GT(min_after, min_before);
  }
}

TEST_P(Optimization, NeverLowersQualityAndKeepsDeviceSizesAndCopyCounts) {
  const int devices = GetParam();
  for (std::uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const BrickGrid grid = grid_of(6, 6, 6);
    const int cap = std::min(grid.brick_count() / 2, 3 * grid.brick_count() / devices);
    for (Objective objective : {Objective::spread, Objective::cluster}) {
      Rng rng(seed);
      Distribution dist = initial_distribution(grid.brick_count(), std::vector<int>(devices, cap), true, rng);
      const Distribution before = dist;
      const auto stats = optimize_distribution(grid, dist, objective);
      EXPECT_TRUE(stats.converged);
      EXPECT_GT(stats.swaps, 0);
      if (objective == Objective::spread) {
        EXPECT_GT(total_quality(grid, dist), total_quality(grid, before));
      } else {
        EXPECT_LT(total_quality(grid, dist), total_quality(grid, before));
      }
      // Swaps trade bricks: every device keeps its size and every brick its number of copies, so (a) and (b) survive.
      EXPECT_EQ(sizes(dist), sizes(before));
      EXPECT_EQ(copies_per_brick(dist, grid.brick_count()), copies_per_brick(before, grid.brick_count()));
      expect_well_formed(dist, grid.brick_count());
    }
  }
}

TEST_P(Optimization, EndsWithNoDevicePairLeftAnImprovingSwap) {
  const int devices = GetParam();
  for (std::uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const BrickGrid grid = grid_of(4, 4, 4);
    Rng rng(seed);
    Distribution dist = initial_distribution(grid.brick_count(), std::vector<int>(devices, 20), true, rng);
    const auto stats = optimize_distribution(grid, dist, Objective::spread);
    ASSERT_TRUE(stats.converged);
    // Every valid swap of every pair, by brute force: none may gain beyond the tolerance.
    const QualityTracker tracker(grid, dist);
    for (int p = 0; p < devices; ++p) {
      for (int q = p + 1; q < devices; ++q) {
        const DeviceId d0(p), d1(q);
        for (BrickId b0 : dist.bricks_of[d0.index()]) {
          for (BrickId b1 : dist.bricks_of[d1.index()]) {
            if (tracker.holds(d1, b0) || tracker.holds(d0, b1)) continue;
            EXPECT_LE(tracker.swap_delta(d0, b0, d1, b1), 1e-12 * (tracker.quality(d0) + tracker.quality(d1)));
          }
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Devices, Optimization, ::testing::Range(2, 17));

// Listing 2 must stop on inputs where no swap helps or every swap ties.
TEST(Optimization, TerminatesOnDegenerateInputs) {
  const BrickGrid grid = grid_of(3, 3, 3);
  const int n = grid.brick_count();
  auto check = [&](Distribution dist, const char* what) {
    const Distribution before = dist;
    for (Objective objective : {Objective::spread, Objective::cluster}) {
      Distribution d = before;
      const auto stats = optimize_distribution(grid, d, objective);
      EXPECT_TRUE(stats.converged) << what;
      EXPECT_LE(stats.rounds, 2) << what;
      EXPECT_EQ(stats.swaps, 0) << what;
      EXPECT_EQ(d.bricks_of, before.bricks_of) << what;
    }
  };
  std::vector<BrickId> all(static_cast<std::size_t>(n));
  for (int b = 0; b < n; ++b) all[static_cast<std::size_t>(b)] = BrickId(b);
  std::vector<BrickId> half(all.begin(), all.begin() + n / 2);
  check(Distribution{{all}}, "one device");
  check(Distribution{{all, all, all}}, "capacity = all bricks");
  check(Distribution{{half, half, half, half}}, "all devices identical");
  Distribution singles;
  for (BrickId b : all) singles.bricks_of.push_back({b});
  check(singles, "as many devices as bricks");  // every swap of single bricks changes nothing
  check(Distribution{}, "no devices");
  check(Distribution{{{}, {}, half}}, "empty devices");
}

TEST(Optimization, TerminatesOnASymmetricInput) {
  // Two devices on a 2×2×2 grid, each holding one colour of the checkerboard; the optimum for spreading.
  const BrickGrid grid = grid_of(2, 2, 2);
  Distribution dist{{{}, {}}};
  for (int b = 0; b < 8; ++b) {
    const BrickCoord c = grid.coord(BrickId(b));
    dist.bricks_of[(c.i + c.j + c.k) % 2].emplace_back(b);
  }
  const Distribution before = dist;
  const auto spread = optimize_distribution(grid, dist, Objective::spread);
  EXPECT_TRUE(spread.converged);
  EXPECT_EQ(spread.swaps, 0);
  EXPECT_EQ(dist.bricks_of, before.bricks_of);
  const auto cluster = optimize_distribution(grid, dist, Objective::cluster);
  EXPECT_TRUE(cluster.converged);
  EXPECT_GT(cluster.swaps, 0);
  EXPECT_LT(total_quality(grid, dist), total_quality(grid, before));
}

TEST(Optimization, AZeroWorkBudgetLeavesTheDistributionAsItWas) {
  const BrickGrid grid = grid_of(4, 4, 4);
  Rng rng(3);
  Distribution dist = initial_distribution(64, std::vector<int>(6, 20), true, rng);
  const Distribution before = dist;
  const auto stats = optimize_distribution(grid, dist, Objective::spread, {.max_work = 0});
  EXPECT_FALSE(stats.converged);
  EXPECT_EQ(stats.swaps, 0);
  EXPECT_EQ(dist.bricks_of, before.bricks_of);
}

TEST(Optimization, ASmallWorkBudgetStopsEarlyWithAValidBetterDistribution) {
  const BrickGrid grid = grid_of(6, 6, 6);
  Rng rng(3);
  const Distribution start = initial_distribution(216, std::vector<int>(12, 54), true, rng);
  Distribution full = start, cut = start;
  const auto full_stats = optimize_distribution(grid, full, Objective::spread);
  const auto cut_stats = optimize_distribution(grid, cut, Objective::spread, {.max_work = full_stats.work / 10});
  EXPECT_TRUE(full_stats.converged);
  EXPECT_FALSE(cut_stats.converged);
  EXPECT_LT(cut_stats.swaps, full_stats.swaps);
  EXPECT_GE(cut_stats.work, full_stats.work / 10);  // it stops at the first search after the budget ran out
  EXPECT_GT(total_quality(grid, cut), total_quality(grid, start));
  EXPECT_EQ(copies_per_brick(cut, 216), copies_per_brick(start, 216));
  expect_well_formed(cut, 216);
}

// The table's bounds are checked before it is built: one entry or one addition over either bound and Listing 2 does
// not run, at the bound it runs as without bounds. Here 6 devices × 64 bricks = 384 entries, 120 held × 64 = 7680
// additions.
TEST(Optimization, ATableOverItsBoundsIsNotBuiltAndTheDistributionStaysAsListingOneMadeIt) {
  const BrickGrid grid = grid_of(4, 4, 4);
  Rng rng(3);
  const Distribution start = initial_distribution(64, std::vector<int>(6, 20), true, rng);
  Distribution unbounded = start;
  const auto free_stats = optimize_distribution(grid, unbounded, Objective::spread);
  ASSERT_TRUE(free_stats.converged);
  ASSERT_GT(free_stats.swaps, 0);
  EXPECT_FALSE(free_stats.table_too_large);
  for (const OptimizeOptions& over :
       {OptimizeOptions{.max_table_entries = 383}, OptimizeOptions{.max_table_additions = 7679}}) {
    Distribution dist = start;
    const auto stats = optimize_distribution(grid, dist, Objective::spread, over);
    EXPECT_TRUE(stats.table_too_large);
    EXPECT_FALSE(stats.converged);
    EXPECT_EQ(stats.rounds, 0);
    EXPECT_EQ(stats.work, 0);
    EXPECT_EQ(dist.bricks_of, start.bricks_of);
  }
  Distribution at = start;
  const auto at_stats =
      optimize_distribution(grid, at, Objective::spread, {.max_table_entries = 384, .max_table_additions = 7680});
  EXPECT_FALSE(at_stats.table_too_large);
  EXPECT_EQ(at_stats.swaps, free_stats.swaps);
  EXPECT_EQ(at.bricks_of, unbounded.bricks_of);
}

// Where every device holds every brick no swap exists: Listing 2 is done at once, whatever the bounds (so that
// 1024³ in 8³ bricks, 2M bricks, on devices with room for all of them is not refused as too large a table).
TEST(Optimization, EveryDeviceHoldingEveryBrickIsConvergedWithoutATable) {
  const BrickGrid grid = grid_of(3, 3, 3);
  Rng rng(5);
  Distribution dist = initial_distribution(27, std::vector<int>(4, 27), true, rng);
  ASSERT_EQ(redundancy_factor(dist, 27), 4.0);
  const Distribution before = dist;
  const auto stats = optimize_distribution(grid, dist, Objective::cluster, {.max_table_entries = 0});
  EXPECT_TRUE(stats.converged);
  EXPECT_FALSE(stats.table_too_large);
  EXPECT_EQ(stats.swaps, 0);
  EXPECT_EQ(dist.bricks_of, before.bricks_of);
}

TEST(Optimization, RejectsBadOptionsAndLeavesTheInputAlone) {
  const BrickGrid grid = grid_of(2, 2, 1);
  Distribution dist{{{BrickId(1), BrickId(0)}}};
  EXPECT_THROW((void)optimize_distribution(grid, dist, Objective::spread), std::invalid_argument);
  EXPECT_EQ(dist.bricks_of[0], (std::vector<BrickId>{BrickId(1), BrickId(0)}));
  Distribution ok{{{BrickId(0)}, {BrickId(1)}}};
  EXPECT_THROW((void)optimize_distribution(grid, ok, Objective::spread, {.rel_tolerance = -1}), std::invalid_argument);
  EXPECT_THROW((void)optimize_distribution(grid, ok, Objective::spread, {.max_work = -1}), std::invalid_argument);
  EXPECT_THROW((void)optimize_distribution(grid, ok, Objective::spread, {.max_table_entries = -1}),
               std::invalid_argument);
  EXPECT_THROW((void)optimize_distribution(grid, ok, Objective::spread, {.max_table_additions = -1}),
               std::invalid_argument);
}

class Variants : public ::testing::TestWithParam<int> {};  // devices; each test runs two seeds

TEST_P(Variants, ClusterGivesALowerTotalQualityThanStandard) {
  const int devices = GetParam();
  for (std::uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const BrickGrid grid = grid_of(5, 5, 5);
    DistributionParams params{.capacity = std::vector<int>(devices, std::min(62, 3 * 125 / devices)), .seed = seed};
    const double standard = total_quality(grid, distribute(grid, params));
    params.variant = DistributionVariant::cluster;
    EXPECT_LT(total_quality(grid, distribute(grid, params)), standard);
    params.variant = DistributionVariant::no_redundancy;
    const double spread_single = total_quality(grid, distribute(grid, params));
    params.variant = DistributionVariant::cluster_no_redundancy;
    EXPECT_LT(total_quality(grid, distribute(grid, params)), spread_single);
  }
}

TEST_P(Variants, NoRedundancyPutsEveryBrickOnExactlyOneDeviceBeforeAndAfterOptimising) {
  const int devices = GetParam();
  for (std::uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const BrickGrid grid = grid_of(5, 5, 5);
    for (auto variant : {DistributionVariant::no_redundancy, DistributionVariant::cluster_no_redundancy}) {
      for (bool optimize : {false, true}) {
        const DistributionParams params{.capacity = std::vector<int>(devices, std::min(62, 3 * 125 / devices)),
                                        .variant = variant,
                                        .seed = seed,
                                        .optimize = optimize};
        const Distribution dist = distribute(grid, params);
        EXPECT_EQ(copies_per_brick(dist, 125), std::vector<int>(125, 1)) << to_string(variant) << " " << optimize;
        EXPECT_DOUBLE_EQ(redundancy_factor(dist, 125), 1.0);
      }
    }
  }
}

TEST_P(Variants, TheSameSeedGivesTheSameDistributionAndAnotherSeedAnother) {
  const int devices = GetParam();
  for (std::uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const BrickGrid grid = grid_of(5, 5, 5);
    for (auto variant : {DistributionVariant::standard, DistributionVariant::cluster,
                         DistributionVariant::no_redundancy, DistributionVariant::cluster_no_redundancy}) {
      DistributionParams params{
          .capacity = std::vector<int>(devices, std::min(62, 2 * 125 / devices)), .variant = variant, .seed = seed};
      OptimizeStats first_stats, second_stats;
      const Distribution first = distribute(grid, params, &first_stats);
      // Something else in between must not matter: no hidden state.
      (void)distribute(grid_of(3, 4, 5), {.capacity = {7, 9, 11}, .seed = 99});
      const Distribution second = distribute(grid, params, &second_stats);
      EXPECT_EQ(first.bricks_of, second.bricks_of) << to_string(variant);
      EXPECT_EQ(first_stats.swaps, second_stats.swaps);
      params.seed = seed + 1000;
      EXPECT_NE(distribute(grid, params).bricks_of, first.bricks_of) << to_string(variant);
    }
  }
}

// From 3 devices on, so that capacities of at most half the bricks still hold every brick once.
INSTANTIATE_TEST_SUITE_P(Devices, Variants, ::testing::Values(3, 4, 5, 8, 16));

TEST(Distribute, WithoutOptimisingIsListingOneAlone) {
  const BrickGrid grid = grid_of(4, 4, 4);
  Rng rng(5);
  const Distribution init = initial_distribution(64, std::vector<int>(5, 30), true, rng);
  OptimizeStats stats;
  stats.swaps = 123;
  EXPECT_EQ(distribute(grid, {.capacity = std::vector<int>(5, 30), .seed = 5, .optimize = false}, &stats).bricks_of,
            init.bricks_of);
  EXPECT_EQ(stats.swaps, 0);
}

TEST(Distribute, RejectsNoDevices) { EXPECT_THROW((void)distribute(grid_of(2, 2, 2), {}), std::invalid_argument); }

// ---------------------------------------------------------------------------------------------------------------
// The paper's setup and the summary functions

TEST(PaperSetup, FourAndEightDevicesOfTenBricksGiveRedundancy40And80Over27) {
  const BrickGrid grid = paper_grid();
  ASSERT_EQ(grid.brick_count(), 27);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    for (auto variant : {DistributionVariant::standard, DistributionVariant::cluster}) {
      const Distribution four = distribute(grid, {.capacity = {10, 10, 10, 10}, .variant = variant, .seed = seed});
      EXPECT_DOUBLE_EQ(redundancy_factor(four, 27), 40.0 / 27);
      EXPECT_EQ(max_copies(four, 27), 2);  // 40 copies of 27 bricks: 13 twice, 14 once
      const Distribution eight =
          distribute(grid, {.capacity = std::vector<int>(8, 10), .variant = variant, .seed = seed});
      EXPECT_DOUBLE_EQ(redundancy_factor(eight, 27), 80.0 / 27);
      EXPECT_EQ(max_copies(eight, 27), 3);  // 80 copies: 26 bricks three times, one twice
      const auto copies = copies_per_brick(eight, 27);
      EXPECT_EQ(std::count(copies.begin(), copies.end(), 2), 1);
    }
  }
}

TEST(PaperSetup, OptimisingRaisesTheMeanMinimumBrickDistanceOverSeeds) {  // criterion (d) at the paper's density
  // With 10 of 27 bricks a device always has neighbours at first; Eq. 1 pulls some apart (over 100 seeds the mean
  // minimum distance rises from 1.000 to about 1.01), which is all the paper's objective does for (d) here.
  const BrickGrid grid = paper_grid();
  for (int devices : {4, 8}) {
    double before = 0, after = 0;
    for (std::uint64_t seed = 1; seed <= 100; ++seed) {
      Rng rng(seed);
      Distribution dist = initial_distribution(27, std::vector<int>(devices, 10), true, rng);
      for (const auto& list : dist.bricks_of) before += min_distance(grid, list);
      (void)optimize_distribution(grid, dist, Objective::spread);
      for (const auto& list : dist.bricks_of) after += min_distance(grid, list);
    }
    // Means over devices and seeds: exactly 1 before (every device starts with adjacent bricks), and after
    // optimisation above it but by little (measured 1.0124 with 4 devices, 1.0057 with 8).
    const double n = 100.0 * devices;
    EXPECT_EQ(before / n, 1.0) << devices << " devices";
    EXPECT_GT(after / n, 1.0) << devices << " devices";
    EXPECT_LT(after / n, 1.02) << devices << " devices";
  }
}

TEST(DistributionSummary, CountsCopiesAndHoldersOfAHandMadeDistribution) {
  const Distribution dist{{{BrickId(0), BrickId(2)}, {BrickId(2), BrickId(3)}, {}, {BrickId(2)}}};
  EXPECT_EQ(copies_per_brick(dist, 5), (std::vector<int>{1, 0, 3, 1, 0}));
  EXPECT_EQ(max_copies(dist, 5), 3);
  EXPECT_DOUBLE_EQ(redundancy_factor(dist, 5), 5.0 / 5);
  const auto holders = holders_of(dist, 5);
  EXPECT_EQ(holders[2], (std::vector<DeviceId>{DeviceId(0), DeviceId(1), DeviceId(3)}));
  EXPECT_TRUE(holders[1].empty());
  EXPECT_EQ(max_copies(Distribution{}, 0), 0);
  EXPECT_THROW((void)copies_per_brick(dist, 3), std::invalid_argument);  // brick 3 is outside
  EXPECT_THROW((void)redundancy_factor(dist, 0), std::invalid_argument);
}

}  // namespace
}  // namespace brickyard
