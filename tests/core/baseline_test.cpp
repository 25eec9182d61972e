#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "core/baseline.hpp"
#include "core/rng.hpp"

// Every expected assignment below was worked out by hand from the rule in core/baseline.hpp; the comments show it.
namespace brickyard {
namespace {

std::vector<int> owners(const std::vector<DeviceId>& o) {
  std::vector<int> out;
  for (const DeviceId d : o) out.push_back(d.value());
  return out;
}

TEST(BaselineNames, RoundTripAndAnUnknownNameListsTheValidOnes) {
  for (const auto k : {BaselineKind::none, BaselineKind::round_robin, BaselineKind::contiguous, BaselineKind::random,
                       BaselineKind::replicated, BaselineKind::lpt, BaselineKind::equalizer}) {
    EXPECT_EQ(parse_baseline_kind(to_string(k)), k);
  }
  try {
    (void)parse_baseline_kind("diy");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("round-robin"), std::string::npos) << e.what();
  }
}

TEST(RoundRobinOwners, DealsBrickBToDeviceBModD) {
  EXPECT_EQ(owners(round_robin_owners(7, std::vector<int>{3, 3, 3})), (std::vector<int>{0, 1, 2, 0, 1, 2, 0}));
}

TEST(RoundRobinOwners, AFullDeviceIsSkippedAndABrickWithoutRoomStaysUnassigned) {
  // Capacities 1 and 3: b0 → 0, b1 → 1, b2: 0 is full → 1, b3 → 1, b4: both full → none.
  EXPECT_EQ(owners(round_robin_owners(5, std::vector<int>{1, 3})), (std::vector<int>{0, 1, 1, 1, -1}));
}

TEST(ContiguousOwners, GivesEachDeviceOneRunOfIds) {
  // floor(b·3/7) for b = 0..6: 0 0 0 1 1 2 2.
  EXPECT_EQ(owners(contiguous_owners(7, std::vector<int>{3, 3, 3})), (std::vector<int>{0, 0, 0, 1, 1, 2, 2}));
}

TEST(ContiguousOwners, AFullDevicePassesTheRestOfItsRunToTheNext) {
  // floor(b·2/4) = 0 0 1 1, but device 0 holds one brick: b1 goes on to device 1.
  EXPECT_EQ(owners(contiguous_owners(4, std::vector<int>{1, 5})), (std::vector<int>{0, 1, 1, 1}));
}

TEST(RandomOwners, DealsAFisherYatesPermutationRoundRobin) {
  // Independent computation: the same shuffle of the ids, then the i-th of them to device i mod 3.
  Rng a(5), b(5);
  const std::vector<DeviceId> got = random_owners(7, std::vector<int>{3, 3, 3}, a);
  std::vector<std::int32_t> order{0, 1, 2, 3, 4, 5, 6};
  shuffle(std::span<std::int32_t>(order), b);
  std::vector<int> expected(7);
  for (std::size_t i = 0; i < order.size(); ++i) expected[static_cast<std::size_t>(order[i])] = static_cast<int>(i % 3);
  EXPECT_EQ(owners(got), expected);
  EXPECT_NE(owners(got), owners(round_robin_owners(7, std::vector<int>{3, 3, 3})));  // seed 5 does reorder
}

TEST(DistributionOfOwners, ListsEachDevicesBricksAscending) {
  const Distribution d =
      distribution_of_owners(std::vector<DeviceId>{DeviceId(1), DeviceId(0), DeviceId(1), DeviceId(-1)}, 2);
  ASSERT_EQ(d.bricks_of.size(), 2U);
  EXPECT_EQ(d.bricks_of[0], (std::vector<BrickId>{BrickId(1)}));
  EXPECT_EQ(d.bricks_of[1], (std::vector<BrickId>{BrickId(0), BrickId(2)}));
}

TEST(LptOwners, PutsTheHeaviestBrickOnTheLeastLoadedDevice) {
  // 5 → d0 (5, 0); 4 → d1 (5, 4); 3 → d1 (5, 7); 3 → d0 (8, 7); 2 → d1 (8, 9).
  const std::vector<DeviceId> current(5, DeviceId(0));
  EXPECT_EQ(owners(lpt_owners(std::vector<double>{5, 4, 3, 3, 2}, current, std::vector<int>{10, 10}, {})),
            (std::vector<int>{0, 1, 1, 0, 1}));
}

TEST(LptOwners, OnEqualLoadsTheCurrentOwnerKeepsItsBrick) {
  // b0 (held by 1): loads 0, 0 tie → stays on 1; b1 (held by 0): 0 is then the least loaded.
  EXPECT_EQ(owners(lpt_owners(std::vector<double>{1, 1}, std::vector<DeviceId>{DeviceId(1), DeviceId(0)},
                              std::vector<int>{2, 2}, {})),
            (std::vector<int>{1, 0}));
}

TEST(LptOwners, RespectsCapacityAndSpeed) {
  // Capacity: 3 → d0, then d0 is full: 2 and 1 → d1.
  EXPECT_EQ(owners(lpt_owners(std::vector<double>{3, 2, 1}, std::vector<DeviceId>(3, DeviceId(0)),
                              std::vector<int>{1, 5}, {})),
            (std::vector<int>{0, 1, 1}));
  // Speeds 1 and 3: 4 → d1 (4 against 4/3); 4 → d1 again (4 against 8/3).
  EXPECT_EQ(owners(lpt_owners(std::vector<double>{4, 4}, std::vector<DeviceId>(2, DeviceId(0)), std::vector<int>{2, 2},
                              std::vector<double>{1, 3})),
            (std::vector<int>{1, 1}));
}

TEST(EqualizerWindows, CentreEachDevicesMemoryOnItsFirstRange) {
  // 8 bricks, 2 devices: ranges [0, 4) and [4, 8). Capacity 4: the windows are the ranges.
  const EqualizerWindows w = equalizer_windows(8, std::vector<int>{4, 4});
  EXPECT_EQ(w.lo, (std::vector<double>{0, 4}));
  EXPECT_EQ(w.hi, (std::vector<double>{4, 8}));
  // Capacity 6: centres 2 and 6 → [-1, 5) and [3, 9), shifted into [0, 8): [0, 6) and [2, 8).
  const EqualizerWindows v = equalizer_windows(8, std::vector<int>{6, 6});
  EXPECT_EQ(v.lo, (std::vector<double>{0, 2}));
  EXPECT_EQ(v.hi, (std::vector<double>{6, 8}));
}

TEST(EqualizerRebalance, CutsWhereTheLastFramesTimesSayTheWorkHalves) {
  // Bounds 0 | 4 | 8, times 6 and 2: densities 1.5 and 0.5 per brick, total 8; half (4) is reached at 4 / 1.5.
  const EqualizerWindows w = equalizer_windows(8, std::vector<int>{6, 6});
  const std::vector<double> bounds{0, 4, 8};
  const std::vector<double> undamped = equalizer_rebalance(bounds, std::vector<double>{6, 2}, {}, w, 0.0);
  EXPECT_DOUBLE_EQ(undamped[1], 8.0 / 3.0);
  EXPECT_EQ(undamped[0], 0);
  EXPECT_EQ(undamped[2], 8);
  // Damping 0.5 moves the bound half way: (4 + 8/3) / 2.
  EXPECT_DOUBLE_EQ(equalizer_rebalance(bounds, std::vector<double>{6, 2}, {}, w, 0.5)[1], 10.0 / 3.0);
  // Equal times leave the bounds where they are; damping 1 never moves them.
  EXPECT_DOUBLE_EQ(equalizer_rebalance(bounds, std::vector<double>{3, 3}, {}, w, 0.0)[1], 4.0);
  EXPECT_DOUBLE_EQ(equalizer_rebalance(bounds, std::vector<double>{6, 2}, {}, w, 1.0)[1], 4.0);
}

TEST(EqualizerRebalance, ABoundStaysInsideBothNeighboursWindows) {
  // Windows [0, 4) and [4, 8): the only bound both allow is 4, however uneven the times.
  const EqualizerWindows w = equalizer_windows(8, std::vector<int>{4, 4});
  EXPECT_DOUBLE_EQ(equalizer_rebalance(std::vector<double>{0, 4, 8}, std::vector<double>{6, 2}, {}, w, 0.0)[1], 4.0);
}

TEST(EqualizerRebalance, AFasterDeviceGetsTheShareOfItsSpeed) {
  // Times 6 and 2 at speeds 1 and 3: work 6 and 6, density 1.5 each; device 0's share is 1/4 of 12 = 3 → bound 2.
  const EqualizerWindows w = equalizer_windows(8, std::vector<int>{8, 8});
  EXPECT_DOUBLE_EQ(
      equalizer_rebalance(std::vector<double>{0, 4, 8}, std::vector<double>{6, 2}, std::vector<double>{1, 3}, w, 0)[1],
      2.0);
}

TEST(EqualizerRebalance, RefusesADampingOutsideZeroToOne) {
  const EqualizerWindows w = equalizer_windows(8, std::vector<int>{8, 8});
  EXPECT_THROW((void)equalizer_rebalance(std::vector<double>{0, 4, 8}, std::vector<double>{1, 1}, {}, w, 1.5),
               std::invalid_argument);
}

TEST(EqualizerShares, SplitsTheBrickABoundCuts) {
  const std::vector<BrickShare> s = equalizer_shares(std::vector<double>{0, 2.5, 4});
  ASSERT_EQ(s.size(), 5U);  // d0: b0, b1, half of b2; d1: the other half of b2, b3
  EXPECT_EQ(s[2].brick, BrickId(2));
  EXPECT_EQ(s[2].device, DeviceId(0));
  EXPECT_DOUBLE_EQ(s[2].fraction, 0.5);
  EXPECT_EQ(s[3].brick, BrickId(2));
  EXPECT_EQ(s[3].device, DeviceId(1));
  EXPECT_DOUBLE_EQ(s[3].fraction, 0.5);
  EXPECT_EQ(s[4].brick, BrickId(3));
  EXPECT_DOUBLE_EQ(s[4].fraction, 1.0);
}

TEST(DistributionOfWindows, HoldsTheWindowsBricks) {
  const Distribution d = distribution_of_windows(equalizer_windows(8, std::vector<int>{6, 6}), 8);
  EXPECT_EQ(d.bricks_of[0].size(), 6U);
  EXPECT_EQ(d.bricks_of[1].front(), BrickId(2));
  EXPECT_EQ(d.bricks_of[1].back(), BrickId(7));
}

}  // namespace
}  // namespace brickyard
