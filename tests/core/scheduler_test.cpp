#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "core/rng.hpp"
#include "core/scheduler.hpp"

namespace brickyard {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

std::vector<DeviceId> ids(std::initializer_list<int> devices) {
  std::vector<DeviceId> out;
  for (const int d : devices) out.emplace_back(d);
  return out;
}

JobSet all_held(const std::vector<double>& costs, int devices) {
  JobSet jobs;
  std::vector<DeviceId> hs;
  for (int d = 0; d < devices; ++d) hs.emplace_back(d);
  for (const double c : costs) jobs.add(c, hs);
  return jobs;
}

double time_on(const ScheduleProblem& p, const JobSet& jobs, std::size_t j, DeviceId d) {
  const double speed = p.speeds.empty() ? 1.0 : p.speeds[d.index()];
  return jobs.cost[j] / speed + (jobs.holders_of(j).empty() ? *p.upload_cost : 0.0);
}

// Every job once, on a holder (or, with upload, anywhere and counted); loads and makespan recomputed independently.
void expect_valid(const ScheduleProblem& p, const JobSet& jobs, const Schedule& s) {
  ASSERT_EQ(s.device_of_job.size(), jobs.size());
  ASSERT_EQ(s.load.size(), static_cast<std::size_t>(p.devices));
  std::vector<double> load(static_cast<std::size_t>(p.devices), 0.0);
  int uploads = 0;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const DeviceId d = s.device_of_job[j];
    ASSERT_GE(d.value(), 0);
    ASSERT_LT(d.value(), p.devices);
    const auto hs = jobs.holders_of(j);
    if (hs.empty()) {
      ASSERT_TRUE(p.upload_cost.has_value());
      ++uploads;
    } else {
      EXPECT_NE(std::find(hs.begin(), hs.end(), d), hs.end()) << "job " << j << " on a non-holder";
    }
    load[d.index()] += time_on(p, jobs, j, d);
  }
  EXPECT_EQ(s.uploads, uploads);
  for (std::size_t d = 0; d < load.size(); ++d) EXPECT_NEAR(s.load[d], load[d], 1e-12 * std::max(1.0, load[d]));
  EXPECT_EQ(s.makespan, *std::max_element(s.load.begin(), s.load.end()));
}

// The optimum by enumerating every placement.
double brute_force(const ScheduleProblem& p, const JobSet& jobs, std::size_t j, std::vector<double>& load) {
  if (j == jobs.size()) return *std::max_element(load.begin(), load.end());
  std::vector<DeviceId> options(jobs.holders_of(j).begin(), jobs.holders_of(j).end());
  if (options.empty()) {
    for (int d = 0; d < p.devices; ++d) options.emplace_back(d);
  }
  double best = std::numeric_limits<double>::infinity();
  for (const DeviceId d : options) {
    const double t = time_on(p, jobs, j, d);
    load[d.index()] += t;
    best = std::min(best, brute_force(p, jobs, j + 1, load));
    load[d.index()] -= t;
  }
  return best;
}

double brute_force(const ScheduleProblem& p, const JobSet& jobs) {
  std::vector<double> load(static_cast<std::size_t>(p.devices), 0.0);
  return brute_force(p, jobs, 0, load);
}

struct RandomCase {
  ScheduleProblem problem;
  JobSet jobs;
};

// Heavy-tailed costs with zeros and exact ties; each device holds a job with probability `density` (at least one
// holder, except that with upload on some jobs have none).
RandomCase random_case(std::uint64_t seed, std::size_t n, int devices, double density, bool speeds, bool upload) {
  Rng rng(seed);
  RandomCase rc;
  rc.problem.devices = devices;
  if (speeds) {
    for (int d = 0; d < devices; ++d) rc.problem.speeds.push_back(rng.uniform(0.5, 2.0));
  }
  if (upload) rc.problem.upload_cost = rng.uniform(0.5, 3.0);
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint64_t kind = rng.below(10);
    const double c = kind == 0 ? 0.0 : kind < 3 ? 2.0 : std::pow(1.0 - rng.uniform01(), -1.0 / 1.3);
    std::vector<DeviceId> hs;
    for (int d = 0; d < devices; ++d) {
      if (rng.uniform01() < density) hs.emplace_back(d);
    }
    if (hs.empty() && !(upload && rng.below(2) == 0))
      hs.emplace_back(static_cast<int>(rng.below(static_cast<std::uint64_t>(devices))));
    shuffle(std::span<DeviceId>(hs), rng);  // holder order must not matter
    rc.jobs.add(c, hs, BrickId(static_cast<std::int32_t>(j)));
  }
  return rc;
}

TEST(ScheduleGreedy, PlacesJobsByCostDescendingOnTheHolderLeastLoadedAfterAddingIt) {
  const ScheduleProblem p{2, {}, {}};
  const JobSet jobs = all_held({2, 5, 3, 3}, 2);
  const Schedule s = schedule_greedy(p, jobs);
  // 5 → d0; 3 (job 2) → d1; 3 (job 3) → d1 (6 < 8); 2 → d0 (7 < 8).
  EXPECT_EQ(s.device_of_job, ids({0, 0, 1, 1}));
  EXPECT_EQ(s.load, (std::vector<double>{7, 6}));
  EXPECT_EQ(s.makespan, 7);
  EXPECT_EQ(s.lower_bound, 6.5);  // total 13 / 2 devices
  expect_valid(p, jobs, s);
}

TEST(ScheduleGreedy, TiesGoToTheLowestDeviceIdWhateverTheHolderOrder) {
  const ScheduleProblem p{4, {}, {}};
  JobSet jobs;
  jobs.add(1, ids({3, 1, 2}));
  jobs.add(1, ids({3, 2, 1}));
  jobs.add(1, ids({3, 2, 1}));
  const Schedule s = schedule_greedy(p, jobs);
  EXPECT_EQ(s.device_of_job, ids({1, 2, 3}));
}

TEST(ScheduleGreedy, EqualCostsArePlacedInJobOrder) {
  const ScheduleProblem p{2, {}, {}};
  const JobSet jobs = all_held({1, 4, 1, 1}, 2);
  // 4 → d0, then the three 1s by index: job 0 → d1, job 2 → d1, job 3 → d1 (3 < 5).
  EXPECT_EQ(schedule_greedy(p, jobs).device_of_job, ids({1, 0, 1, 1}));
}

TEST(ScheduleGreedy, SpeedsScaleLoads) {
  JobSet one;
  one.add(6, ids({0, 1}));
  const Schedule fast = schedule_greedy({2, {1, 3}, {}}, one);
  EXPECT_EQ(fast.device_of_job, ids({1}));
  EXPECT_EQ(fast.load, (std::vector<double>{0, 2}));

  const RandomCase rc = random_case(9, 40, 5, 0.5, false, false);
  const Schedule base = schedule_greedy(rc.problem, rc.jobs);
  ScheduleProblem doubled = rc.problem;
  doubled.speeds.assign(5, 2.0);
  const Schedule twice = schedule_greedy(doubled, rc.jobs);
  EXPECT_EQ(twice.device_of_job, base.device_of_job);
  for (std::size_t d = 0; d < 5; ++d) EXPECT_EQ(twice.load[d], base.load[d] / 2);
  EXPECT_EQ(twice.lower_bound, base.lower_bound / 2);
  expect_valid(doubled, rc.jobs, twice);
}

TEST(ScheduleGreedy, AJobNoDeviceHoldsGoesAnywhereForTheUploadCost) {
  ScheduleProblem p{3, {1, 1, 2}, 10.0};
  JobSet jobs;
  jobs.add(30, ids({0}));
  jobs.add(4, {});
  jobs.add(8, ids({1}));
  const Schedule s = schedule_greedy(p, jobs);
  // 30 → d0; 8 → d1; the upload 4 → d2: 4/2 + 10 = 12 beats d1 (8 + 14) and d0.
  EXPECT_EQ(s.device_of_job, ids({0, 2, 1}));
  EXPECT_EQ(s.uploads, 1);
  EXPECT_EQ(s.load[2], 12);
  expect_valid(p, jobs, s);
}

TEST(Validate, AJobNoDeviceHoldsWithoutUploadIsAnErrorNamingJobAndBrick) {
  JobSet jobs;
  jobs.add(1, ids({0}), BrickId(3));
  jobs.add(1, ids({1}), BrickId(4));
  jobs.add(1, {}, BrickId(17));
  try {
    schedule_greedy({2, {}, {}}, jobs);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("job 2"), std::string::npos) << what;
    EXPECT_NE(what.find("brick 17"), std::string::npos) << what;
  }
}

std::string validation_error(const ScheduleProblem& p, const JobSet& jobs) {
  try {
    validate(p, jobs);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Validate, RejectsEachMalformedInputNamingTheValue) {
  JobSet good;
  good.add(1, ids({0, 1}), BrickId(5));
  EXPECT_EQ(validation_error({2, {}, {}}, good), "");
  EXPECT_NE(validation_error({0, {}, {}}, good).find("devices"), std::string::npos);
  EXPECT_NE(validation_error({2, {1}, {}}, good).find("speeds"), std::string::npos);
  EXPECT_NE(validation_error({2, {1, 0}, {}}, good).find("speeds[1]"), std::string::npos);
  EXPECT_NE(validation_error({2, {1, -2}, {}}, good).find("speeds[1]"), std::string::npos);
  EXPECT_NE(validation_error({2, {1, inf}, {}}, good).find("speeds[1]"), std::string::npos);
  EXPECT_NE(validation_error({2, {}, -1.0}, good).find("upload"), std::string::npos);
  for (const double bad : {-1.0, std::nan(""), inf}) {
    JobSet jobs;
    jobs.add(1, ids({0}));
    jobs.add(bad, ids({1}), BrickId(8));
    const std::string e = validation_error({2, {}, {}}, jobs);
    EXPECT_NE(e.find("job 1 (brick 8)"), std::string::npos) << e;
    EXPECT_NE(e.find("cost"), std::string::npos) << e;
  }
  JobSet out_of_range;
  out_of_range.add(1, ids({0, 2}), BrickId(6));
  EXPECT_NE(validation_error({2, {}, {}}, out_of_range).find("job 0 (brick 6): holder 2 out of range"),
            std::string::npos);
  JobSet negative;
  negative.add(1, ids({-1}));
  EXPECT_NE(validation_error({2, {}, {}}, negative).find("holder -1"), std::string::npos);
  JobSet twice;
  twice.add(1, ids({0}));
  twice.add(1, ids({1, 0, 1}), BrickId(2));
  EXPECT_NE(validation_error({2, {}, {}}, twice).find("job 1 (brick 2): holder 1 listed twice"), std::string::npos);
  JobSet no_bricks = good;
  no_bricks.brick.clear();
  EXPECT_EQ(validation_error({2, {}, {}}, no_bricks), "");
  no_bricks.brick.resize(3);
  EXPECT_NE(validation_error({2, {}, {}}, no_bricks).find("brick"), std::string::npos);
  JobSet bad_offsets = good;
  bad_offsets.offset.back() = 5;
  EXPECT_NE(validation_error({2, {}, {}}, bad_offsets).find("offsets"), std::string::npos);
}

TEST(SchedulerKind, ParsesAndPrintsTheThreeNames) {
  for (const SchedulerKind k : {SchedulerKind::greedy, SchedulerKind::improved, SchedulerKind::exact}) {
    EXPECT_EQ(parse_scheduler_kind(to_string(k)), k);
  }
  EXPECT_EQ(to_string(SchedulerKind::improved), "improved");
  try {
    parse_scheduler_kind("optimal");
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'optimal'"), std::string::npos) << e.what();
  }
}

// LPT's textbook worst case on two machines: greedy 7, optimum 6 ({3,3} and {2,2,2}).
TEST(ScheduleImproved, FixesTheClassicGreedyCounterexample) {
  const ScheduleProblem p{2, {}, {}};
  const JobSet jobs = all_held({3, 3, 2, 2, 2}, 2);
  EXPECT_EQ(schedule_greedy(p, jobs).makespan, 7);
  const Schedule improved = schedule_improved(p, jobs);
  EXPECT_EQ(improved.makespan, 6);
  expect_valid(p, jobs, improved);
  EXPECT_EQ(schedule_exact(p, jobs).makespan, 6);
  EXPECT_EQ(schedule_lower_bound(p, jobs), 6);
}

// Greedy puts both 3s on device 0 (the tie goes to the lowest id, then job 1 has no other holder); only moving job 0
// away helps, and device 1 has nothing to swap.
TEST(ScheduleImproved, MovesAJobOffTheMakespanDevice) {
  const ScheduleProblem p{2, {}, {}};
  JobSet jobs;
  jobs.add(3, ids({0, 1}));
  jobs.add(3, ids({0}));
  EXPECT_EQ(schedule_greedy(p, jobs).makespan, 6);
  const Schedule improved = schedule_improved(p, jobs);
  EXPECT_EQ(improved.device_of_job, ids({1, 0}));
  EXPECT_EQ(improved.makespan, 3);
}

// Greedy: job 0 → d0, job 1 → d1 (ties to the lowest id), job 2 → d0 (its only holder): loads 8, 4, 0. No single
// move or swap helps; moving job 0 to d1 and job 1 on to d2 does.
TEST(ScheduleImproved, MovesJobsAlongAChainOfTwoDevices) {
  const ScheduleProblem p{3, {}, {}};
  JobSet jobs;
  jobs.add(4, ids({0, 1}));
  jobs.add(4, ids({1, 2}));
  jobs.add(4, ids({0}));
  EXPECT_EQ(schedule_greedy(p, jobs).load, (std::vector<double>{8, 4, 0}));
  const Schedule improved = schedule_improved(p, jobs);
  EXPECT_EQ(improved.device_of_job, ids({1, 2, 0}));
  EXPECT_EQ(improved.makespan, 4);
}

TEST(ScheduleImproved, ZeroStepsIsGreedy) {
  const RandomCase rc = random_case(4, 30, 4, 0.6, true, false);
  const Schedule greedy = schedule_greedy(rc.problem, rc.jobs);
  const Schedule none = schedule_improved(rc.problem, rc.jobs, 0);
  EXPECT_EQ(none.device_of_job, greedy.device_of_job);
  EXPECT_EQ(none.load, greedy.load);
}

TEST(ScheduleLowerBound, IsTheLargestJobOnItsFastestHolder) {
  JobSet jobs;
  jobs.add(10, ids({0, 1}));
  jobs.add(1, ids({0}));
  EXPECT_EQ(schedule_lower_bound({3, {1, 4, 8}, {}}, jobs), 2.5);
}

TEST(ScheduleLowerBound, IsTotalWorkOverTotalSpeed) {
  EXPECT_EQ(schedule_lower_bound({2, {}, {}}, all_held({1, 1, 1, 1, 1, 1}, 2)), 3);
  EXPECT_EQ(schedule_lower_bound({2, {1, 3}, {}}, all_held({2, 2, 2, 2}, 2)), 2);
}

TEST(ScheduleLowerBound, CountsWorkOnlyOneDeviceCanDo) {
  JobSet jobs;
  for (int i = 0; i < 3; ++i) jobs.add(2, ids({0}));
  jobs.add(0.5, ids({0, 1}));
  EXPECT_EQ(schedule_lower_bound({2, {}, {}}, jobs), 6);
}

TEST(ScheduleLowerBound, CountsWorkConfinedToAHolderSet) {
  JobSet jobs;
  for (int i = 0; i < 4; ++i) jobs.add(3, ids({1, 0}));
  jobs.add(1, ids({2}));
  jobs.add(1, ids({0}));
  // {0,1} must do 12 + 1 = 13 → 6.5; the total bound is 14 / 3 and the largest job 3.
  const ScheduleProblem p{3, {}, {}};
  EXPECT_EQ(schedule_lower_bound(p, jobs), 6.5);
  EXPECT_EQ(schedule_exact(p, jobs).makespan, 7);
}

TEST(ScheduleLowerBound, CountsAnUploadAtItsCheapest) {
  JobSet jobs;
  jobs.add(4, {});
  // Largest job: 4 / 2 + 10 on the fastest device; work: (4 + 10 · 1) / 3.
  EXPECT_EQ(schedule_lower_bound({2, {1, 2}, 10.0}, jobs), 12);
}

TEST(ScheduleExact, RefusesMoreThanMaxJobs) {
  const JobSet jobs = all_held(std::vector<double>(6, 1.0), 2);
  EXPECT_THROW(schedule_exact({2, {}, {}}, jobs, 5), std::invalid_argument);
  EXPECT_NO_THROW(schedule_exact({2, {}, {}}, jobs, 6));
}

TEST(Schedule, NoJobsGiveAnEmptySchedule) {
  const JobSet none;
  for (const SchedulerKind k : {SchedulerKind::greedy, SchedulerKind::improved, SchedulerKind::exact}) {
    const Schedule s = schedule(k, {3, {}, {}}, none);
    EXPECT_TRUE(s.device_of_job.empty());
    EXPECT_EQ(s.load, (std::vector<double>{0, 0, 0}));
    EXPECT_EQ(s.makespan, 0);
    EXPECT_EQ(s.lower_bound, 0);
  }
}

TEST(Schedule, AReusedWorkspaceGivesTheAnswersOfAFreshOne) {
  ScheduleWorkspace ws;
  Schedule out;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    const RandomCase rc =
        random_case(seed, 6 + seed, static_cast<int>(1 + seed % 5), 0.5, seed % 2 == 0, seed % 3 == 0);
    for (const SchedulerKind k : {SchedulerKind::greedy, SchedulerKind::improved, SchedulerKind::exact}) {
      schedule(k, rc.problem, rc.jobs, ws, out);
      const Schedule fresh = schedule(k, rc.problem, rc.jobs);
      EXPECT_EQ(out.device_of_job, fresh.device_of_job);
      EXPECT_EQ(out.load, fresh.load);
      EXPECT_EQ(out.lower_bound, fresh.lower_bound);
      EXPECT_EQ(out.uploads, fresh.uploads);
    }
  }
}

// Seeds × device counts × holder densities, with and without speeds and upload.
class SchedulersOnRandomInstances : public ::testing::TestWithParam<std::tuple<int, int, double>> {
 protected:
  [[nodiscard]] RandomCase make(std::size_t n) const {
    const auto [seed, devices, density] = GetParam();
    const auto s = static_cast<std::uint64_t>(seed);
    return random_case(s * 1000 + n, n, devices, density, s % 2 == 1, s % 4 == 2);
  }
};

TEST_P(SchedulersOnRandomInstances, ExactMatchesBruteForceAndBoundsOrderAsTheyMust) {
  const RandomCase rc = make(7);
  const Schedule greedy = schedule_greedy(rc.problem, rc.jobs);
  const Schedule improved = schedule_improved(rc.problem, rc.jobs);
  const Schedule exact = schedule_exact(rc.problem, rc.jobs);
  expect_valid(rc.problem, rc.jobs, greedy);
  expect_valid(rc.problem, rc.jobs, improved);
  expect_valid(rc.problem, rc.jobs, exact);
  const double optimum = brute_force(rc.problem, rc.jobs);
  EXPECT_NEAR(exact.makespan, optimum, 1e-9 * optimum);
  EXPECT_GE(exact.makespan, exact.lower_bound * (1 - 1e-12));
  EXPECT_LE(exact.makespan, improved.makespan);
  EXPECT_LE(improved.makespan, greedy.makespan);
  EXPECT_EQ(greedy.lower_bound, exact.lower_bound);
  EXPECT_EQ(greedy.lower_bound, schedule_lower_bound(rc.problem, rc.jobs));
}

TEST_P(SchedulersOnRandomInstances, LargerInstancesKeepTheOrderLowerBoundExactImprovedGreedy) {
  const RandomCase rc = make(14);
  const Schedule greedy = schedule_greedy(rc.problem, rc.jobs);
  const Schedule improved = schedule_improved(rc.problem, rc.jobs);
  const Schedule exact = schedule_exact(rc.problem, rc.jobs);
  expect_valid(rc.problem, rc.jobs, improved);
  expect_valid(rc.problem, rc.jobs, exact);
  EXPECT_GE(exact.makespan, exact.lower_bound * (1 - 1e-12));
  EXPECT_LE(exact.makespan, improved.makespan);
  EXPECT_LE(improved.makespan, greedy.makespan);
}

// Uniform integer costs: the lower bound is rarely tight and improved often not optimal, so the search itself is
// what this checks (the last assertion makes sure of that).
class ScheduleExactOnHardInstances : public ::testing::TestWithParam<int> {};

TEST_P(ScheduleExactOnHardInstances, MatchesBruteForceWhereLocalSearchFallsShort) {
  const int devices = GetParam();
  int searched = 0;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    Rng rng(seed * 7919 + static_cast<std::uint64_t>(devices));
    const ScheduleProblem p{devices, {}, {}};
    JobSet jobs;
    for (int j = 0; j < 9; ++j) {
      std::vector<DeviceId> hs;
      for (int d = 0; d < devices; ++d) {
        if (rng.uniform01() < 0.7) hs.emplace_back(d);
      }
      if (hs.empty()) hs.emplace_back(static_cast<int>(rng.below(static_cast<std::uint64_t>(devices))));
      jobs.add(static_cast<double>(1 + rng.below(20)), hs);
    }
    const Schedule improved = schedule_improved(p, jobs);
    const Schedule exact = schedule_exact(p, jobs);
    expect_valid(p, jobs, exact);
    EXPECT_EQ(exact.makespan, brute_force(p, jobs)) << "seed " << seed;
    searched += exact.makespan < improved.makespan;
  }
  EXPECT_GE(searched, 5);
}

INSTANTIATE_TEST_SUITE_P(Devices, ScheduleExactOnHardInstances, ::testing::Values(3, 4));

std::string case_name(const ::testing::TestParamInfo<std::tuple<int, int, double>>& param_info) {
  const auto& [seed, devices, density] = param_info.param;
  return "seed" + std::to_string(seed) + "_devices" + std::to_string(devices) + "_density" +
         std::to_string(static_cast<int>(density * 100));
}

INSTANTIATE_TEST_SUITE_P(Grid, SchedulersOnRandomInstances,
                         ::testing::Combine(::testing::Range(0, 8), ::testing::Values(1, 2, 3, 5),
                                            ::testing::Values(0.25, 0.6, 1.0)),
                         case_name);

}  // namespace
}  // namespace brickyard
