// Numerical hard cases of core/: extreme magnitudes, exact ties, symmetric inputs, long runs of incremental sums,
// many devices, and cameras exactly on the planes where boxes meet. Each test says why its case is hard.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/cost_model.hpp"
#include "core/distribution.hpp"
#include "core/job_tree.hpp"
#include "core/rng.hpp"
#include "core/scheduler.hpp"
#include "core/sim_time.hpp"

namespace brickyard {
namespace {

// --- simulated time -------------------------------------------------------------------------------------------

TEST(HardCases, TenMillionFramesOfAccumulatedSimulatedTimeStayExactWhereADoubleSumDrifts) {
  // A frame of 1/60 s is 16666667 ns once rounded; 10^7 of them are exactly 166666670000000 ns (computed by hand).
  // A double sum of 16.666667 ms drifts (the value has no exact binary form), which is why time is integer.
  const SimTime frame = SimTime::from_ms(1000.0 / 60.0);
  ASSERT_EQ(frame.ns(), 16666667);
  SimTime total = SimTime::zero();
  double drifting_ms = 0;
  for (int f = 0; f < 10'000'000; ++f) {
    total += frame;
    drifting_ms += 1000.0 / 60.0;
  }
  EXPECT_EQ(total.ns(), std::int64_t{166666670000000});
  EXPECT_NE(drifting_ms, 1000.0 / 60.0 * 1e7) << "the double sum was expected to drift; the test lost its point";
  // The mean the simulator reports (sum in ns × 1e-6 / frames) is the frame time exactly.
  EXPECT_EQ(static_cast<double>(total.ns()) * 1e-6 / 1e7, 16.666667);
}

TEST(HardCases, DurationsNearTheClocksLimitAreRefusedInsteadOfWrappingAround) {
  const SimTime big = SimTime::from_ns(std::int64_t{1} << 62);
  EXPECT_THROW((void)(big + big), SimTimeOverflow);
  EXPECT_THROW((void)SimTime::from_ms(std::numeric_limits<double>::infinity()), SimTimeOverflow);
  EXPECT_THROW((void)SimTime::from_ms(std::nan("")), SimTimeOverflow);
  EXPECT_EQ(SimTime::from_ms(1e9).ns(), std::int64_t{1'000'000'000'000'000});  // 10^9 ms, 11.6 days
  EXPECT_EQ(SimTime::from_ms(1e-9).ns(), 0);                                   // a picosecond rounds to zero
}

// --- scheduler --------------------------------------------------------------------------------------------------

JobSet all_held(const std::vector<double>& costs, int devices) {
  std::vector<DeviceId> everyone;
  for (int d = 0; d < devices; ++d) everyone.push_back(DeviceId(d));
  JobSet set;
  for (double c : costs) set.add(c, everyone);
  return set;
}

TEST(HardCases, JobCostsFromANanosecondToElevenDaysInOneFrameAreAllPlacedAndTheBigOneAlone) {
  // 19 jobs of 1e-9, 1e-8, …, 1e9 ms on 4 devices. Greedy puts 1e9 first on device 0; every other job is smaller
  // than 1e9 in total (sum 1.11e8), so all go to devices 1–3 and the makespan is 1e9 exactly (by hand).
  std::vector<double> costs;
  for (int e = -9; e <= 9; ++e) costs.push_back(std::pow(10.0, e));
  const ScheduleProblem p{4, {}, {}};
  const JobSet set = all_held(costs, 4);
  for (const SchedulerKind kind : {SchedulerKind::greedy, SchedulerKind::improved, SchedulerKind::exact}) {
    const Schedule s = schedule(kind, p, set);
    ASSERT_EQ(s.device_of_job.size(), costs.size());
    EXPECT_EQ(s.makespan, 1e9) << to_string(kind);
    EXPECT_EQ(s.device_of_job.back(), DeviceId(0)) << to_string(kind);
    for (std::size_t j = 0; j + 1 < costs.size(); ++j) EXPECT_NE(s.device_of_job[j], DeviceId(0)) << j;
    EXPECT_LE(s.lower_bound, s.makespan);
    EXPECT_EQ(s.lower_bound, 1e9);
    // Every job's cost is in some load: the loads add up to the costs' sum (1e9 dominates; the rest are summed
    // in the same greedy order, so compare with tolerance of one ulp of the total).
    const double total = std::accumulate(s.load.begin(), s.load.end(), 0.0);
    EXPECT_NEAR(total, std::accumulate(costs.begin(), costs.end(), 0.0), 1e9 * 1e-15);
  }
  // In simulated time the smallest jobs round to zero nanoseconds and the largest stays exact.
  EXPECT_EQ(SimTime::from_ms(costs.front()).ns(), 0);
  EXPECT_EQ(SimTime::from_ms(costs.back()).ns(), std::int64_t{1'000'000'000'000'000});
}

TEST(HardCases, JobCostsFromANanosecondToElevenDaysSplitOnlyTheExpensiveBricks) {
  // Eq. 2 with 16 bricks whose estimates span 1e-9 … 1e9 ms: a = total / (2 · 1²) = 5.0005…e8 (the small bricks
  // add 1.1e5 to the total), so only the 1e9 brick is above a, and one split makes halves of 5e8 ≤ a (by hand).
  // The tiny estimates neither vanish nor turn into NaN, and the total is conserved.
  const BrickGrid grid({128, 64, 64}, 32);  // 4 × 2 × 2 = 16 bricks
  JobForest forest(grid, 0);
  std::vector<double> est(16, 0.0);
  for (int b = 0; b < 16; ++b) est[static_cast<std::size_t>(b)] = b == 7 ? 1e9 : std::pow(10.0, b - 9 - (b > 7));
  forest.set_estimates(est);
  const double a = split_threshold(forest.total_estimate(), 2, 1, 0.0);
  EXPECT_GT(a, 5e8);
  const JobForest::UpdateStats stats = forest.update(a, {1, 0, 0}, SplitLimits{});
  EXPECT_EQ(stats.splits, 1);
  EXPECT_EQ(forest.job_count(), 17u);
  double sum = 0;
  for (const Job& j : forest.leaves()) {
    EXPECT_TRUE(std::isfinite(j.estimate));
    sum += j.estimate;
  }
  EXPECT_EQ(forest.total_estimate(), std::accumulate(est.begin(), est.end(), 0.0));
  EXPECT_NEAR(sum, forest.total_estimate(), 1e9 * 1e-15);
}

TEST(HardCases, AllEqualCostsAreResolvedByJobAndDeviceIdTheSameWayEveryRun) {
  // 10 equal jobs on 4 devices, everyone holds everything: greedy's ties go to the lowest load, then the lowest
  // device id, so job j lands on device j mod 4 (by hand). Repeated runs, and a fresh workspace or one reused
  // after another problem, all give that.
  const JobSet set = all_held(std::vector<double>(10, 2.5), 4);
  const ScheduleProblem p{4, {}, {}};
  ScheduleWorkspace ws;
  Schedule first;
  schedule_greedy(p, set, ws, first);
  for (std::size_t j = 0; j < 10; ++j) EXPECT_EQ(first.device_of_job[j], DeviceId(static_cast<std::int32_t>(j % 4)));
  EXPECT_EQ(first.load, (std::vector<double>{7.5, 7.5, 5, 5}));
  for (int run = 0; run < 50; ++run) {
    Schedule again;
    schedule_greedy(ScheduleProblem{7, {}, {}}, all_held(std::vector<double>(run + 1, 1.0), 7), ws, again);
    schedule_greedy(p, set, ws, again);
    EXPECT_EQ(again.device_of_job, first.device_of_job);
    EXPECT_EQ(again.load, first.load);
  }
  for (const SchedulerKind kind : {SchedulerKind::improved, SchedulerKind::exact}) {
    const Schedule a = schedule(kind, p, set);
    const Schedule b = schedule(kind, p, set);
    EXPECT_EQ(a.device_of_job, b.device_of_job) << to_string(kind);
    EXPECT_EQ(a.makespan, 7.5) << to_string(kind);  // 10 jobs on 4 devices: 3 + 3 + 2 + 2 is optimal
  }
}

TEST(HardCases, AHundredThousandDevicesWithOneBrickEachAreDistributedAndScheduledOneToOne) {
  // 10^5 bricks of 8³, 10^5 devices of room for one brick each, no redundancy.
  const int n = 100000;
  const BrickGrid g({800, 800, 80}, 8);  // 100 × 100 × 10 = 100000 bricks
  ASSERT_EQ(g.brick_count(), n);
  DistributionParams dp;
  dp.capacity.assign(static_cast<std::size_t>(n), 1);
  OptimizeStats stats;
  const Distribution dist = distribute(g, dp, &stats);
  ASSERT_EQ(dist.device_count(), n);
  // A device of one brick has Eq. 1 = 0 whatever it holds: no swap can gain, so Listing 2 has nothing to do; it
  // must say so, not report that its table (10^5 × 10^5 entries) was too large to build.
  EXPECT_TRUE(stats.converged);
  EXPECT_FALSE(stats.table_too_large);
  EXPECT_EQ(redundancy_factor(dist, n), 1.0);
  EXPECT_EQ(max_copies(dist, n), 1);
  const std::vector<std::vector<DeviceId>> holders = holders_of(dist, n);
  JobSet set;
  for (int b = 0; b < n; ++b) set.add(1.0 + b % 7, holders[static_cast<std::size_t>(b)], BrickId(b));
  const Schedule s = schedule_greedy(ScheduleProblem{n, {}, {}}, set);
  EXPECT_EQ(s.makespan, 7.0);
  EXPECT_EQ(s.lower_bound, 7.0);
  for (int b = 0; b < n; ++b) ASSERT_EQ(s.device_of_job[static_cast<std::size_t>(b)], holders[b][0]);
  EXPECT_EQ(split_threshold(7.0 * n, n, 1, 0.0), 7.0);
}

// --- Eq. 2 --------------------------------------------------------------------------------------------------------

TEST(HardCases, EqTwoWithZeroTotalCostGivesRAndSplitsNothingButMergesEverything) {
  EXPECT_EQ(split_threshold(0.0, 8, 3, 5.0), 5.0);
  EXPECT_EQ(split_threshold(0.0, 8, 3, 0.0), 0.0);
  EXPECT_EQ(split_threshold(0.0, 1, 0, 0.0), 0.0);  // b = 0 counts as 1, no division by zero
  // a = 0 and every estimate 0: nothing is strictly above a, and every sibling pair sums to 0 ≤ a, so a forest
  // split earlier merges back to one job per brick.
  const BrickGrid grid({64, 64, 64}, 32);
  JobForest forest(grid, 1.0);
  (void)forest.update(0.1, {0, 0, 1}, SplitLimits{2, 8});
  ASSERT_GT(forest.job_count(), 8u);
  forest.set_estimates(std::vector<double>(forest.job_count(), 0.0));
  const JobForest::UpdateStats stats = forest.update(split_threshold(0.0, 2, 2, 0.0), {0, 0, 1}, SplitLimits{2, 8});
  EXPECT_EQ(stats.splits, 0);
  EXPECT_EQ(forest.job_count(), 8u);
  EXPECT_EQ(forest.total_estimate(), 0.0);
}

TEST(HardCases, EqTwoWithOneJobHoldingAllTheCostSplitsOnlyThatJobDownToTheDepthLimit) {
  // Brick 5 holds all 1000 ms: a = 1000 / (4 · 2²) = 62.5 (by hand). Halving 1000 reaches 62.5 after 4 levels
  // (1000/16 = 62.5, not above a), so brick 5 becomes 16 jobs of 62.5; the other 7 bricks stay whole at 0.
  const BrickGrid grid({64, 64, 64}, 32);
  JobForest forest(grid, 0.0);
  std::vector<double> est(8, 0.0);
  est[5] = 1000;
  forest.set_estimates(est);
  const double a = split_threshold(forest.total_estimate(), 4, 2, 0.0);
  EXPECT_EQ(a, 62.5);
  (void)forest.update(a, {0.3, 0.5, 0.8}, SplitLimits{6, 2});
  EXPECT_EQ(forest.job_count(), 7u + 16u);
  int of_five = 0;
  for (const Job& j : forest.leaves()) {
    if (j.box.brick == BrickId(5)) {
      ++of_five;
      EXPECT_EQ(j.estimate, 62.5);
      EXPECT_EQ(j.box.depth(), 4);
    } else {
      EXPECT_EQ(j.estimate, 0.0);
      EXPECT_EQ(j.box.depth(), 0);
    }
  }
  EXPECT_EQ(of_five, 16);
  // With the depth limit at 2 the job stops at 4 pieces of 250, above a: allowed, since it may not split.
  JobForest limited(grid, 0.0);
  limited.set_estimates(est);
  (void)limited.update(a, {0.3, 0.5, 0.8}, SplitLimits{2, 2});
  EXPECT_EQ(limited.job_count(), 7u + 4u);
}

// --- Listing 2 and Eq. 1 ----------------------------------------------------------------------------------------

TEST(HardCases, ListingTwoTerminatesOnPerfectlySymmetricInputs) {
  // Symmetric inputs make every swap's gain an exact tie with its mirror image, and a swap and its reverse have
  // gains of opposite sign; a tolerance-free comparison of floating sums could cycle. Three cases: two devices
  // holding mirror halves of a 2×2×2 grid, a checkerboard on 4×4×4, and every device holding every brick.
  const BrickGrid small({64, 64, 64}, 32);
  Distribution mirror{
      {{BrickId(0), BrickId(3), BrickId(5), BrickId(6)}, {BrickId(1), BrickId(2), BrickId(4), BrickId(7)}}};
  for (const Objective obj : {Objective::spread, Objective::cluster}) {
    Distribution d = mirror;
    const OptimizeStats s = optimize_distribution(small, d, obj);
    EXPECT_TRUE(s.converged);
    EXPECT_LE(s.rounds, 10);
  }
  const BrickGrid grid({128, 128, 128}, 32);
  Distribution board(std::vector<std::vector<BrickId>>(2));
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    const BrickCoord c = grid.coord(BrickId(b));
    board.bricks_of[static_cast<std::size_t>((c.i + c.j + c.k) % 2)].push_back(BrickId(b));
  }
  for (const Objective obj : {Objective::spread, Objective::cluster}) {
    Distribution d = board;
    const OptimizeStats s = optimize_distribution(grid, d, obj);
    EXPECT_TRUE(s.converged);
    EXPECT_LT(s.rounds, 100);
  }
  Distribution full(std::vector<std::vector<BrickId>>(3));
  for (auto& v : full.bricks_of)
    for (std::int32_t b = 0; b < grid.brick_count(); ++b) v.push_back(BrickId(b));
  const OptimizeStats s = optimize_distribution(grid, full, Objective::spread);
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(s.swaps, 0);
}

TEST(HardCases, IncrementalEqOneAfterAMillionSwapsEqualsAFreshSumExactly) {
  // Floating-point bookkeeping would drift over 10^6 updates; the tracker's fixed-point table must not. The
  // reference is a tracker built from scratch on the final distribution (exact equality), and device_quality()'s
  // direct O(n²) sum (equal up to its own rounding).
  const BrickGrid grid({96, 64, 64}, 16);  // 6 × 4 × 4 = 96 bricks
  Rng rng(7);
  Distribution dist(std::vector<std::vector<BrickId>>(2));
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) dist.bricks_of[b % 3 == 0 ? 0u : 1u].push_back(BrickId(b));
  QualityTracker tracker(grid, dist);
  for (int s = 0; s < 1'000'000; ++s) {
    const auto& b0s = tracker.distribution().bricks_of[0];
    const auto& b1s = tracker.distribution().bricks_of[1];
    const BrickId b0 = b0s[static_cast<std::size_t>(rng.below(b0s.size()))];
    const BrickId b1 = b1s[static_cast<std::size_t>(rng.below(b1s.size()))];
    tracker.swap(DeviceId(0), b0, DeviceId(1), b1);
  }
  const QualityTracker fresh(grid, tracker.distribution());
  for (int d = 0; d < 2; ++d) {
    EXPECT_EQ(tracker.quality(DeviceId(d)), fresh.quality(DeviceId(d))) << d;
    const double direct = device_quality(grid, tracker.distribution().bricks_of[static_cast<std::size_t>(d)]);
    EXPECT_NEAR(tracker.quality(DeviceId(d)), direct, 1e-9 * direct) << d;
  }
  EXPECT_EQ(tracker.total_quality(), fresh.total_quality());
}

// --- cost model on the planes where boxes meet --------------------------------------------------------------------

// Samples and rays of the 8 bricks of a 2×2×2 grid add up exactly to those of the whole box for any camera
// (half-open intervals on one lattice), and nothing is NaN. The hard cameras sit exactly on a brick plane, on an
// edge where two planes meet, on the corner where three do, and look along an axis, so ray directions have zero
// components and slab tests divide by zero.
void expect_bricks_add_up(const CameraPose& pose, const char* what) {
  const BrickGrid grid({64, 64, 64}, 32);
  const Camera cam = make_camera(pose, 40.0, 33, 33);  // odd size: the centre pixel's ray is the forward axis
  const Box3 whole{{0, 0, 0}, {64, 64, 64}};
  const RayStats all = trace_box(cam, whole, 1.0, 1);
  RayStats sum;
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    const RayStats s = trace_box(cam, to_world(grid.voxels(BrickId(b))), 1.0, 1);
    ASSERT_TRUE(std::isfinite(s.samples) && std::isfinite(s.rays)) << what;
    sum.samples += s.samples;
    const RayStats e = estimate_box(cam, to_world(grid.voxels(BrickId(b))), 1.0);
    ASSERT_TRUE(std::isfinite(e.samples) && std::isfinite(e.rays) && e.samples >= 0 && e.rays >= 0) << what;
  }
  EXPECT_GT(all.samples, 0) << what;
  EXPECT_EQ(sum.samples, all.samples) << what;
}

TEST(HardCases, CamerasExactlyOnBrickPlanesEdgesAndCornersCountEverySampleOnceInTheCostModel) {
  // Outside the volume, on the extension of the plane x = 32 (between the two brick columns), looking along +y.
  expect_bricks_add_up({{32, -40, 20}, {32, 10, 20}}, "on the plane x = 32, along +y");
  // On the edge x = 32, z = 32, looking along +y: the centre ray runs inside two brick planes at once.
  expect_bricks_add_up({{32, -40, 32}, {32, 10, 32}}, "on the edge x = z = 32, along +y");
  // On the grid's centre line through the corner (32, 32, 32), looking along the diagonal: the ray passes exactly
  // through the point where all eight bricks meet.
  expect_bricks_add_up({{-20, -20, -20}, {32, 32, 32}}, "through the corner (32, 32, 32)");
  // Inside the volume, exactly on the corner where all eight bricks meet, looking along +x.
  expect_bricks_add_up({{32, 32, 32}, {60, 32, 32}}, "eye on the corner, along +x");
  // On the outer face x = 0 of the volume, looking along +z (grazing the face).
  expect_bricks_add_up({{0, 20, -30}, {0, 20, 10}}, "on the face x = 0, along +z");
}

TEST(HardCases, ARayParallelToAnAxisInsideASharedFaceBelongsToExactlyOneBox) {
  // Two boxes sharing the face x = 32; a ray along +y with x = 32 exactly lies in both slabs' boundary. Half-open:
  // the box [32, 64) holds it, the box [0, 32) does not; a ray at x = 64 (the far face) is in neither.
  const Box3 left{{0, 0, 0}, {32, 64, 64}}, right{{32, 0, 0}, {64, 64, 64}};
  double t0 = 0, t1 = 0;
  EXPECT_FALSE(intersect_ray_box({32, -5, 10}, {0, 1, 0}, left, t0, t1));
  ASSERT_TRUE(intersect_ray_box({32, -5, 10}, {0, 1, 0}, right, t0, t1));
  EXPECT_EQ(t0, 5.0);
  EXPECT_EQ(t1, 69.0);
  EXPECT_FALSE(intersect_ray_box({64, -5, 10}, {0, 1, 0}, right, t0, t1));
  // -0.0 components behave like +0.0.
  EXPECT_TRUE(intersect_ray_box({32, -5, 10}, {-0.0, 1, -0.0}, right, t0, t1));
  // A ray that only touches an edge (zero length inside) is a miss.
  EXPECT_FALSE(intersect_ray_box({-5, 0, 0}, {1, 0, 0}, Box3{{0, 0, 0}, {0, 64, 64}}, t0, t1));
}

}  // namespace
}  // namespace brickyard
