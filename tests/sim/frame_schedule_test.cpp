// One frame's plan on tiny cases. Every expected value was worked out by hand from the rules in core/job_tree.hpp
// (Eq. 2's threshold, the split axis) and core/scheduler.hpp (the greedy), as the comments at each case say.
#include "sim/frame_schedule.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace brickyard {
namespace {

using Ints = std::vector<std::int32_t>;

std::vector<std::int32_t> devices_of(const FrameSchedule& s) {
  std::vector<std::int32_t> d;
  for (const DeviceId id : s.schedule.device_of_job) d.push_back(id.value());
  return d;
}

FrameScheduleSetup setup_of(int devices, bool split, int copies, double r_ms) {
  FrameScheduleSetup s;
  s.problem.devices = devices;
  s.split = split;
  s.copies = copies;
  s.r_ms = r_ms;
  return s;
}

std::vector<std::vector<DeviceId>> held_by(const std::vector<std::vector<std::int32_t>>& ids) {
  std::vector<std::vector<DeviceId>> h;
  for (const auto& devices : ids) {
    h.emplace_back();
    for (const std::int32_t d : devices) h.back().push_back(DeviceId(d));
  }
  return h;
}

// One 32³ brick on 2 devices, both holding it (b = 2), first frame (estimate 1): a = max(1 / (2 · 2²), 0) = 0.125.
// 1 → 0.5 → 0.25 → 0.125 (not above a): three levels of halving, 1 + 2 + 4 = 7 splits, 8 leaves of 16³. Axes: the
// 32³ box ties on every edge, the view direction (1, 0, 0) picks x; then y and z tie at 32 with no view component,
// so the lowest, y; then z. Depth first, low half first: leaf 1 is the high z half of the first (x, y) quarter.
// The greedy gets 8 equal jobs in leaf order and alternates: 0, 1, 0, 1, …
TEST(FrameSchedule, TheFirstFrameSplitsByEq2AndTheGreedyAlternatesEqualJobs) {
  const BrickGrid grid({32, 32, 32}, 32);
  FrameScheduler scheduler(grid, setup_of(2, true, 2, 0.0), held_by({{0, 1}}));
  const FrameSchedule& s = scheduler.plan({1, 0, 0});
  EXPECT_EQ(s.stats.splits, 7);
  EXPECT_EQ(s.stats.merges, 0);
  ASSERT_EQ(scheduler.jobs().size(), 8u);
  const JobBox& second = scheduler.jobs()[1].box;
  EXPECT_EQ(second.level, (std::array<std::uint8_t, 3>{1, 1, 1}));
  EXPECT_EQ(second.index, (std::array<std::uint32_t, 3>{0, 0, 1}));
  EXPECT_EQ(scheduler.jobs()[1].estimate, 0.125);
  EXPECT_EQ(s.job_of, (Ints{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(devices_of(s), (Ints{0, 1, 0, 1, 0, 1, 0, 1}));
  EXPECT_EQ(s.device_offset, (Ints{0, 4, 8}));
  EXPECT_EQ(s.by_device, (Ints{0, 2, 4, 6, 1, 3, 5, 7}));
  EXPECT_EQ(s.slot_of, (Ints{0, 4, 1, 5, 2, 6, 3, 7}));
}

// The same brick with r = 0.3 above total / (D b²) = 0.125: a = 0.3, so 1 → 0.5 → 0.25 stops after x and y: 3
// splits, 4 leaves of 16 × 16 × 32 (levels 1, 1, 0).
TEST(FrameSchedule, AnRAboveTheCostShareStopsSplittingEarlier) {
  const BrickGrid grid({32, 32, 32}, 32);
  FrameScheduler scheduler(grid, setup_of(2, true, 2, 0.3), held_by({{0, 1}}));
  const FrameSchedule& s = scheduler.plan({1, 0, 0});
  EXPECT_EQ(s.stats.splits, 3);
  ASSERT_EQ(scheduler.jobs().size(), 4u);
  for (const Job& j : scheduler.jobs()) EXPECT_EQ(j.box.level, (std::array<std::uint8_t, 3>{1, 1, 0}));
  EXPECT_EQ(devices_of(s), (Ints{0, 1, 0, 1}));
}

// Two 32³ bricks (x 0–32 and 32–64) without splitting; brick 0 on both devices, brick 1 on device 1 only. Frame 0
// (equal estimates, ties by job): job 0 to device 0 (both empty, lowest id), job 1 to its only holder, 1. Then
// estimates 3 and 5: job 1 comes first (5 > 3) and goes to device 1; job 0 then costs 3 on device 0 against 5 + 3
// on device 1, so device 0. Loads 3 and 5.
TEST(FrameSchedule, TheNextFrameOrdersByTheEstimatesSetAndDevicesRenderTheirJobsInThatOrder) {
  const BrickGrid grid({64, 32, 32}, 32);
  FrameScheduler scheduler(grid, setup_of(2, false, 2, 0.0), held_by({{0, 1}, {1}}));
  const FrameSchedule& first = scheduler.plan({0, 0, 1});
  EXPECT_EQ(first.job_of, (Ints{0, 1}));
  EXPECT_EQ(devices_of(first), (Ints{0, 1}));
  EXPECT_EQ(first.by_device, (Ints{0, 1}));

  scheduler.set_estimates(std::vector<double>{3, 5});
  const FrameSchedule& s = scheduler.plan({0, 0, 1});
  EXPECT_EQ(s.stats.splits, 0);
  EXPECT_EQ(s.job_of, (Ints{1, 0}));
  EXPECT_EQ(devices_of(s), (Ints{1, 0}));
  EXPECT_EQ(s.device_offset, (Ints{0, 1, 2}));
  EXPECT_EQ(s.by_device, (Ints{1, 0}));
  EXPECT_EQ(s.slot_of, (Ints{1, 0}));
  EXPECT_EQ(s.schedule.load, (std::vector<double>{3, 5}));
}

// Three bricks held by {0}, {1} and nobody, upload allowed at C = 0.5; estimates 1, 2, 10. The order puts the
// upload job last despite its estimate: jobs 1, 0, 2. The greedy still places by cost: job 2 first, 10.5 on either
// device, so device 0; job 1 (2) on its holder 1; job 0 (1) on its holder 0, loads 11.5 and 2. Device 0 renders
// positions 1 and 2 (job 0, then the upload job), device 1 position 0.
TEST(FrameSchedule, AJobWaitingForAnUploadComesLastInItsDevicesOrder) {
  const BrickGrid grid({96, 32, 32}, 32);
  FrameScheduleSetup setup = setup_of(2, false, 1, 0.0);
  setup.problem.upload_cost = 0.5;
  FrameScheduler scheduler(grid, std::move(setup), held_by({{0}, {1}, {}}));
  EXPECT_TRUE(scheduler.held(BrickId(1)));
  EXPECT_FALSE(scheduler.held(BrickId(2)));
  scheduler.set_estimates(std::vector<double>{1, 2, 10});
  const FrameSchedule& s = scheduler.plan({0, 0, 1});
  EXPECT_EQ(s.job_of, (Ints{1, 0, 2}));
  EXPECT_EQ(devices_of(s), (Ints{1, 0, 0}));
  EXPECT_EQ(s.device_offset, (Ints{0, 2, 3}));
  EXPECT_EQ(s.by_device, (Ints{1, 2, 0}));
  EXPECT_EQ(s.slot_of, (Ints{2, 0, 1}));
  EXPECT_EQ(s.schedule.uploads, 1);
  EXPECT_EQ(s.schedule.load, (std::vector<double>{11.5, 2}));
}

}  // namespace
}  // namespace brickyard
