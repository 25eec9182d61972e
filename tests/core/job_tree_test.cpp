#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <vector>

#include "core/job_tree.hpp"
#include "core/rng.hpp"

namespace brickyard {
namespace {

std::int64_t overlap(const VoxelBox& a, const VoxelBox& b) {
  std::int64_t v = 1;
  for (int k = 0; k < 3; ++k) v *= std::max<std::int64_t>(0, std::min(a.hi[k], b.hi[k]) - std::max(a.lo[k], b.lo[k]));
  return v;
}

bool inside(const VoxelBox& inner, const VoxelBox& outer) {
  for (int k = 0; k < 3; ++k) {
    if (inner.lo[k] < outer.lo[k] || inner.hi[k] > outer.hi[k] || inner.lo[k] >= inner.hi[k]) return false;
  }
  return true;
}

double sum_of(std::span<const Job> jobs) {
  double s = 0;
  for (const Job& j : jobs) s += j.estimate;
  return s;
}

// Heavy-tailed costs with some zeros, so frames both split and merge.
std::vector<double> random_costs(std::size_t n, Rng& rng, double scale) {
  std::vector<double> c(n);
  for (double& x : c) x = rng.below(5) == 0 ? 0.0 : scale * std::pow(1.0 - rng.uniform01(), -1.0 / 1.2);
  return c;
}

Vec3 random_dir(Rng& rng) { return normalize({rng.normal(), rng.normal(), rng.normal()}); }

TEST(JobVoxels, DyadicBoxesFollowTheFloorFormulaForOddExtents) {
  // Second brick of a 21-voxel axis in 11-voxel bricks: [11, 21), extent 10; first brick [0, 11), extent 11.
  const BrickGrid grid({21, 11, 11}, 11);
  JobBox box;
  box.level = {2, 1, 0};
  const std::int64_t x_cuts[5] = {0, 2, 5, 8, 11};  // floor(i * 11 / 4)
  for (std::uint32_t i = 0; i < 4; ++i) {
    box.index = {i, 1, 0};
    const VoxelBox v = job_voxels(grid, box);
    EXPECT_EQ(v.lo[0], x_cuts[i]);
    EXPECT_EQ(v.hi[0], x_cuts[i + 1]);
    EXPECT_EQ(v.lo[1], 5);  // floor(11 / 2)
    EXPECT_EQ(v.hi[1], 11);
    EXPECT_EQ(v.lo[2], 0);
    EXPECT_EQ(v.hi[2], 11);
  }
  box.brick = BrickId(1);
  box.level = {1, 0, 0};
  box.index = {1, 0, 0};
  const VoxelBox v = job_voxels(grid, box);
  EXPECT_EQ(v.lo[0], 16);  // 11 + floor(10 / 2)
  EXPECT_EQ(v.hi[0], 21);
}

TEST(SplitJob, HalvesGetTheNextLevelAndIndices2iAnd2iPlus1) {
  JobBox box;
  box.brick = BrickId(7);
  box.level = {1, 2, 0};
  box.index = {1, 3, 0};
  const auto halves = split_job(box, 1);
  for (int h = 0; h < 2; ++h) {
    EXPECT_EQ(halves[h].brick, BrickId(7));
    EXPECT_EQ(halves[h].level, (std::array<std::uint8_t, 3>{1, 3, 0}));
    EXPECT_EQ(halves[h].index[0], 1U);
    EXPECT_EQ(halves[h].index[1], 6U + static_cast<std::uint32_t>(h));
    EXPECT_EQ(halves[h].depth(), 4);
  }
}

TEST(SplitAxis, IsTheLongestEdgeWhateverTheViewDirection) {
  const VoxelBox box{{0, 0, 0}, {10, 20, 15}};
  EXPECT_EQ(split_axis(box, {1, 0, 0}), 1);
  EXPECT_EQ(split_axis(box, {0, 0, 1}), 1);
  EXPECT_EQ(split_axis(box, {0, 0, 0}), 1);
}

TEST(SplitAxis, TiesGoToTheTiedAxisMostAlignedWithTheViewDirection) {
  const VoxelBox cube{{0, 0, 0}, {16, 16, 16}};
  EXPECT_EQ(split_axis(cube, {0.1, -0.2, 0.97}), 2);
  EXPECT_EQ(split_axis(cube, {0.1, -0.9, 0.3}), 1);
  EXPECT_EQ(split_axis(cube, {-0.8, 0.5, 0.3}), 0);
  // x and z tie as the longest; y is more aligned with the view but is not tied, so it cannot win.
  const VoxelBox xz{{0, 0, 0}, {16, 8, 16}};
  EXPECT_EQ(split_axis(xz, {0.3, 0.9, -0.4}), 2);
  EXPECT_EQ(split_axis(xz, {-0.5, 0.9, 0.4}), 0);
}

TEST(SplitAxis, FurtherTiesGoToTheLowestAxis) {
  const VoxelBox cube{{0, 0, 0}, {16, 16, 16}};
  EXPECT_EQ(split_axis(cube, {0, 0, 0}), 0);
  EXPECT_EQ(split_axis(cube, {0, 0.6, -0.6}), 1);
}

TEST(SplitThreshold, IsEquationTwo) {
  EXPECT_DOUBLE_EQ(split_threshold(80, 8, 2, 1), 80.0 / (8 * 4));
  EXPECT_DOUBLE_EQ(split_threshold(80, 8, 2, 5), 5);   // r is the floor
  EXPECT_DOUBLE_EQ(split_threshold(80, 8, 0, 1), 10);  // b < 1 counts as 1
  EXPECT_DOUBLE_EQ(split_threshold(0, 8, 3, 0), 0);
}

TEST(SplitThreshold, RejectsBadInputNamingIt) {
  EXPECT_THROW(split_threshold(1, 0, 1, 1), std::invalid_argument);
  EXPECT_THROW(split_threshold(-1, 4, 1, 1), std::invalid_argument);
  EXPECT_THROW(split_threshold(std::nan(""), 4, 1, 1), std::invalid_argument);
  EXPECT_THROW(split_threshold(1, 4, 1, -1), std::invalid_argument);
  try {
    split_threshold(1, 0, 1, 1);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("devices"), std::string::npos) << e.what();
  }
}

TEST(JobForest, StartsWithOneRootPerBrickAllEqual) {
  const BrickGrid grid({1024, 1024, 1024}, 352);
  const JobForest forest(grid, 3.5);
  ASSERT_EQ(forest.job_count(), 27U);
  for (std::size_t b = 0; b < 27; ++b) {
    EXPECT_EQ(forest.leaves()[b].box, JobBox{BrickId(static_cast<std::int32_t>(b))});
    EXPECT_EQ(forest.leaves()[b].estimate, 3.5);
  }
  EXPECT_EQ(forest.total_estimate(), 27 * 3.5);
}

TEST(JobForest, EachHalfGetsHalfTheEstimateRecursively) {
  const BrickGrid grid({64, 64, 64}, 64);
  JobForest forest(grid, 4.0);
  const auto stats = forest.update(1.5, {0, 0, 1}, {6, 8});
  // 4 > 1.5 → 2, 2; each 2 > 1.5 → 1, 1; 1 ≤ 1.5 stops. The first cut is along z (cube, view along z); the halves
  // are 64×64×32, so the next cuts are along the tied x and y, view component 0 each → x.
  EXPECT_EQ(stats.splits, 3);
  EXPECT_EQ(stats.merges, 0);
  ASSERT_EQ(forest.job_count(), 4U);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_EQ(forest.leaves()[j].estimate, 1.0);
    EXPECT_EQ(forest.leaves()[j].box.level, (std::array<std::uint8_t, 3>{1, 0, 1}));
    EXPECT_EQ(forest.leaves()[j].box.index[2], j / 2);  // depth first, low half first
    EXPECT_EQ(forest.leaves()[j].box.index[0], j % 2);
  }
}

// The paper splits a leaf whose estimate "exceeds a" (strictly) and merges a sibling pair whose sum no longer "meets
// the splitting criteria", i.e. does not exceed a: sum ≤ a merges.
TEST(JobForest, ALeafAtExactlyAIsNotSplitAndAPairSummingExactlyToAIsMerged) {
  const BrickGrid grid({32, 32, 32}, 32);
  JobForest forest(grid, 2.0);
  EXPECT_EQ(forest.update(2.0, {1, 0, 0}, {6, 1}).splits, 0);
  EXPECT_EQ(forest.job_count(), 1U);
  EXPECT_EQ(forest.update(1.0, {1, 0, 0}, {6, 1}).splits, 1);
  ASSERT_EQ(forest.job_count(), 2U);
  const std::vector<double> costs{0.75, 1.25};
  forest.set_estimates(costs);
  const auto stats = forest.update(2.0, {1, 0, 0}, {6, 1});
  EXPECT_EQ(stats.merges, 1);
  ASSERT_EQ(forest.job_count(), 1U);
  EXPECT_EQ(forest.leaves()[0].estimate, 2.0);
  EXPECT_EQ(forest.leaves()[0].box, JobBox{});
}

TEST(JobForest, MergeUndoesSplitWhenCostsDrop) {
  const BrickGrid grid({100, 90, 80}, 40);
  JobForest forest(grid, 1.0);
  std::vector<double> costs(forest.job_count(), 1.0);
  costs[4] = 1000.0;
  forest.set_estimates(costs);
  const auto split = forest.update(10.0, {0.2, 0.3, 0.9}, {6, 4});
  EXPECT_GT(split.splits, 0);
  EXPECT_GT(forest.job_count(), costs.size());
  forest.set_estimates(std::vector<double>(forest.job_count(), 0.01));
  const auto merged = forest.update(10.0, {0.2, 0.3, 0.9}, {6, 4});
  EXPECT_EQ(merged.merges, split.splits);
  ASSERT_EQ(forest.job_count(), costs.size());
  for (std::size_t b = 0; b < costs.size(); ++b)
    EXPECT_EQ(forest.leaves()[b].box, JobBox{BrickId(static_cast<std::int32_t>(b))});
}

TEST(JobForest, AllZeroCostsNeverSplit) {
  const BrickGrid grid({64, 64, 64}, 16);
  JobForest forest(grid, 0.0);
  const double a = split_threshold(forest.total_estimate(), 8, 3, 0.0);
  EXPECT_EQ(a, 0.0);
  const auto stats = forest.update(a, {0, 0, 1}, {6, 1});
  EXPECT_EQ(stats.splits, 0);
  EXPECT_EQ(forest.job_count(), 64U);
}

TEST(JobForest, RejectsBadEstimatesAndLimits) {
  const BrickGrid grid({16, 16, 16}, 8);
  EXPECT_THROW(JobForest(grid, -1.0), std::invalid_argument);
  EXPECT_THROW(JobForest(grid, std::numeric_limits<double>::infinity()), std::invalid_argument);
  JobForest forest(grid, 1.0);
  EXPECT_THROW(forest.set_estimates(std::vector<double>(7, 1.0)), std::invalid_argument);
  std::vector<double> bad(8, 1.0);
  bad[3] = std::nan("");
  EXPECT_THROW(forest.set_estimates(bad), std::invalid_argument);
  bad[3] = -2;
  try {
    forest.set_estimates(bad);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("[3]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(forest.update(std::nan(""), {}, {}), std::invalid_argument);
  EXPECT_THROW(forest.update(-1, {}, {}), std::invalid_argument);
  EXPECT_THROW(forest.update(1, {}, {-1, 8}), std::invalid_argument);
  EXPECT_THROW(forest.update(1, {}, {33, 8}), std::invalid_argument);
  EXPECT_THROW(forest.update(1, {}, {6, 0}), std::invalid_argument);
}

TEST(JobForest, JobsListsTheLeavesInOrder) {
  const BrickGrid grid({50, 50, 50}, 25);
  JobForest forest(grid, 1.0);
  std::vector<double> costs(8, 1.0);
  costs[2] = 16;
  costs[5] = 8;
  forest.set_estimates(costs);
  forest.update(2.0, {0, 1, 0}, {6, 2});
  const std::vector<Job> copy = forest.jobs();
  std::vector<Job> out(3);
  forest.jobs(out);
  ASSERT_EQ(copy.size(), forest.job_count());
  ASSERT_EQ(out.size(), forest.job_count());
  for (std::size_t j = 0; j < copy.size(); ++j) {
    EXPECT_EQ(copy[j].box, forest.leaves()[j].box);
    EXPECT_EQ(out[j].box, forest.leaves()[j].box);
    if (j > 0) {
      EXPECT_LE(copy[j - 1].box.brick, copy[j].box.brick);
    }
  }
  EXPECT_EQ(copy.size(), 8U - 2U + 8U + 4U);  // brick 2 → 8 leaves of 2, brick 5 → 4 leaves of 2
}

// Grids over cube and non-cube bricks: 352 with a 320 edge brick, odd 11, and flat partial bricks.
struct GridCase {
  Extent3 volume;
  std::int64_t brick;
  SplitLimits limits;
};

void PrintTo(const GridCase& c, std::ostream* os) {
  *os << c.volume.x << "x" << c.volume.y << "x" << c.volume.z << " in " << c.brick << "-bricks, depth "
      << c.limits.max_depth << ", min edge " << c.limits.min_edge;
}

class JobForestOnGrids : public ::testing::TestWithParam<GridCase> {};

// Drives the forest through frames of random heavy-tailed costs, random views and thresholds, checking every frame.
TEST_P(JobForestOnGrids, LeavesTileTheBrickExactlyAndRespectTheLimits) {
  const GridCase& c = GetParam();
  const BrickGrid grid(c.volume, c.brick);
  JobForest forest(grid, 1.0);
  Rng rng(11);
  for (int frame = 0; frame < 12; ++frame) {
    const double before = forest.total_estimate();
    const double a = split_threshold(before, 4, 3, 0.0) * rng.uniform(0.05, 2.0);
    forest.update(a, random_dir(rng), c.limits);
    // Splitting and merging conserve the estimates (up to the rounding of sums taken in another order).
    EXPECT_NEAR(sum_of(forest.leaves()), before, 1e-12 * before);

    std::vector<std::int64_t> covered(static_cast<std::size_t>(grid.brick_count()), 0);
    const std::span<const Job> leaves = forest.leaves();
    for (std::size_t i = 0; i < leaves.size(); ++i) {
      const JobBox& box = leaves[i].box;
      const VoxelBox v = job_voxels(grid, box);
      const VoxelBox brick = grid.voxels(box.brick);
      ASSERT_TRUE(inside(v, brick));
      covered[box.brick.index()] += v.voxels();
      EXPECT_LE(box.depth(), c.limits.max_depth);
      for (int k = 0; k < 3; ++k) {
        if (box.level[k] > 0) {
          EXPECT_GE(v.extent(k), c.limits.min_edge) << "an edge was cut below the minimum";
        }
      }
      // A leaf above a may not split any further.
      if (leaves[i].estimate > a) {
        EXPECT_FALSE(can_split(v, box.depth(), split_axis(v, {}), c.limits));
      }
      // Leaves of one brick are disjoint (with the voxel count below: they tile it).
      for (std::size_t k = i + 1; k < leaves.size() && leaves[k].box.brick == box.brick; ++k) {
        ASSERT_EQ(overlap(v, job_voxels(grid, leaves[k].box)), 0);
      }
    }
    for (int b = 0; b < grid.brick_count(); ++b)
      ASSERT_EQ(covered[static_cast<std::size_t>(b)], grid.voxels(BrickId(b)).voxels());
    forest.set_estimates(random_costs(forest.job_count(), rng, 1.0));
  }
}

// Integer costs stay exact through halving (six levels) and pairwise sums, so conservation can be checked exactly.
TEST_P(JobForestOnGrids, CostsAreConservedThroughSplitAndMerge) {
  const GridCase& c = GetParam();
  const BrickGrid grid(c.volume, c.brick);
  JobForest forest(grid, 64.0);
  Rng rng(5);
  int splits = 0, merges = 0;
  for (int frame = 0; frame < 12; ++frame) {
    const double before = sum_of(forest.leaves());
    const auto stats = forest.update(static_cast<double>(1 + rng.below(512)), random_dir(rng), c.limits);
    splits += stats.splits;
    merges += stats.merges;
    EXPECT_EQ(sum_of(forest.leaves()), before);
    std::vector<double> costs(forest.job_count());
    for (double& x : costs) x = static_cast<double>(64 * rng.below(rng.below(3) == 0 ? 10000 : 20));
    forest.set_estimates(costs);
    EXPECT_EQ(forest.total_estimate(), sum_of(forest.leaves()));
  }
  EXPECT_GT(splits, 0);
  EXPECT_GT(merges, 0);
}

TEST_P(JobForestOnGrids, CostsFrom1eMinus12To1e12BehaveAndTerminate) {
  const GridCase& c = GetParam();
  const BrickGrid grid(c.volume, c.brick);
  JobForest forest(grid, 1e-12);
  Rng rng(3);
  for (int frame = 0; frame < 6; ++frame) {
    std::vector<double> costs(forest.job_count());
    for (double& x : costs) x = std::pow(10.0, rng.uniform(-12, 12));
    if (frame % 2 == 1) costs[0] = 1e12;
    forest.set_estimates(costs);
    const double before = forest.total_estimate();
    const double a = frame == 4 ? 0.0 : split_threshold(before, 8, 3, 1e-12);
    forest.update(a, random_dir(rng), c.limits);
    for (const Job& j : forest.leaves()) {
      ASSERT_TRUE(std::isfinite(j.estimate));
      ASSERT_GE(j.estimate, 0.0);
      ASSERT_LE(j.box.depth(), c.limits.max_depth);
    }
    EXPECT_NEAR(sum_of(forest.leaves()), before, before * 1e-9);
  }
}

// An explicit binary tree written from the paper's text, to check the leaf-list forest against.
struct RefNode {
  JobBox box;
  double cost{0};
  std::unique_ptr<RefNode> low, high;
};

void ref_split(RefNode& node, const BrickGrid& grid, double a, Vec3 view, const SplitLimits& limits) {
  if (node.low) {
    ref_split(*node.low, grid, a, view, limits);
    ref_split(*node.high, grid, a, view, limits);
    return;
  }
  const VoxelBox v = job_voxels(grid, node.box);
  const int axis = split_axis(v, view);
  if (node.cost <= a || !can_split(v, node.box.depth(), axis, limits)) return;
  const auto halves = split_job(node.box, axis);
  node.low = std::make_unique<RefNode>(RefNode{halves[0], node.cost / 2, nullptr, nullptr});
  node.high = std::make_unique<RefNode>(RefNode{halves[1], node.cost / 2, nullptr, nullptr});
  ref_split(*node.low, grid, a, view, limits);
  ref_split(*node.high, grid, a, view, limits);
}

void ref_merge(RefNode& node, double a) {
  if (!node.low) return;
  ref_merge(*node.low, a);
  ref_merge(*node.high, a);
  if (!node.low->low && !node.high->low && node.low->cost + node.high->cost <= a) {
    node.cost = node.low->cost + node.high->cost;
    node.low.reset();
    node.high.reset();
  }
}

void ref_leaves(RefNode& node, std::vector<RefNode*>& out) {
  if (!node.low) {
    out.push_back(&node);
    return;
  }
  ref_leaves(*node.low, out);
  ref_leaves(*node.high, out);
}

TEST_P(JobForestOnGrids, MatchesAnExplicitTreeOverManyFrames) {
  const GridCase& c = GetParam();
  const BrickGrid grid(c.volume, c.brick);
  JobForest forest(grid, 1.0);
  std::vector<RefNode> roots(static_cast<std::size_t>(grid.brick_count()));
  for (std::size_t b = 0; b < roots.size(); ++b) {
    roots[b].box.brick = BrickId(static_cast<std::int32_t>(b));
    roots[b].cost = 1.0;
  }
  Rng rng(21);
  for (int frame = 0; frame < 15; ++frame) {
    const double a = rng.uniform(0.05, 3.0);
    const Vec3 view = random_dir(rng);
    forest.update(a, view, c.limits);
    std::vector<RefNode*> leaves;
    for (RefNode& root : roots) {
      ref_split(root, grid, a, view, c.limits);
      ref_merge(root, a);
      ref_leaves(root, leaves);
    }
    ASSERT_EQ(forest.job_count(), leaves.size()) << "frame " << frame;
    for (std::size_t j = 0; j < leaves.size(); ++j) {
      ASSERT_EQ(forest.leaves()[j].box, leaves[j]->box) << "frame " << frame << " job " << j;
      ASSERT_EQ(forest.leaves()[j].estimate, leaves[j]->cost) << "frame " << frame << " job " << j;
    }
    const std::vector<double> costs = random_costs(leaves.size(), rng, 0.3);
    forest.set_estimates(costs);
    for (std::size_t j = 0; j < leaves.size(); ++j) leaves[j]->cost = costs[j];
  }
}

INSTANTIATE_TEST_SUITE_P(
    Bricks, JobForestOnGrids,
    ::testing::Values(GridCase{{1024, 1024, 1024}, 352, {6, 8}},  // 352³ and 320-edge bricks (the paper)
                      GridCase{{33, 33, 33}, 11, {9, 1}},         // odd 11³ bricks split to single voxels
                      GridCase{{40, 23, 11}, 16, {6, 2}},         // non-cube partial bricks (16×7, 8×…)
                      GridCase{{352, 320, 100}, 352, {12, 4}}),   // one non-cube brick, deep
    [](const auto& param_info) { return "case" + std::to_string(param_info.index); });

}  // namespace
}  // namespace brickyard
