#pragma once
// One frame's plan in the paper's scheme (Sec. 5.1): the job trees split and merged with Eq. 2's threshold from the
// previous frame's estimates, the jobs in the order the scheduler gets them, the schedule, and the order each device
// renders its jobs in. simulate() and the real renderer (brickyard render) both plan with this, so that a replay of
// the real run's measured times schedules alike by construction.
#include <chrono>
#include <cstdint>
#include <span>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/ids.hpp"
#include "core/job_tree.hpp"
#include "core/scheduler.hpp"
#include "core/vec3.hpp"
#include "sim/scene.hpp"

namespace brickyard {

// The first frame's estimate of every brick ("the same, arbitrary value", Sec. 5.1), in ms.
inline constexpr double kInitialEstimateMs = 1.0;

struct FrameScheduleSetup {
  SchedulerKind scheduler{SchedulerKind::greedy};
  ScheduleProblem problem;  // devices, and the speeds and upload cost where the scene has them
  bool split{true};         // the policy splits and merges jobs (splits_jobs)
  int copies{1};            // the most copies of any brick: Eq. 2's b
  double r_ms{0};           // Eq. 2's r
  SplitLimits limits;
};

// The setup of a point's policy (scheduler, splitting, Eq. 2's r, split limits) on its cluster.devices devices, without
// speeds or upload: the effects that add them set those.
FrameScheduleSetup frame_schedule_setup(const SimConfig& config, int copies);

// Positions k (0 … jobs − 1) number the jobs in the order the scheduler gets them: by estimate descending, ties by
// job (leaf order); jobs whose brick no device holds (they wait for an upload) last, so that the upload overlaps the
// device's other work. Each device renders its own jobs in ascending k.
struct FrameSchedule {
  JobForest::UpdateStats stats;             // this frame's splits and merges
  std::vector<std::int32_t> job_of;         // k → its job, an index into FrameScheduler::jobs()
  Schedule schedule;                        // schedule.device_of_job[k]: the device of position k
  std::vector<std::int32_t> device_offset;  // devices + 1 entries: device d renders positions
  std::vector<std::int32_t> by_device;      //   by_device[device_offset[d] … device_offset[d + 1]), ascending
  std::vector<std::int32_t> slot_of;        // k → its index in by_device
  std::chrono::steady_clock::duration schedule_wall{};  // the scheduler's call, as the wall clock measured it
};

// The job trees of every brick (one root per brick at kInitialEstimateMs) and what plans a frame from them.
class FrameScheduler {
 public:
  // holders[b]: the devices that hold brick b (empty: it waits for an upload, which problem.upload_cost allows).
  FrameScheduler(const BrickGrid& grid, FrameScheduleSetup setup, std::vector<std::vector<DeviceId>> holders);

  // Splits and merges the job trees (when the policy splits) for the view direction `view_dir`, orders the jobs and
  // schedules them. The plan and jobs() are valid until the next call.
  const FrameSchedule& plan(Vec3 view_dir);

  // The jobs of the last plan (before the first: the roots), in leaf order.
  [[nodiscard]] std::span<const Job> jobs() const { return forest_.leaves(); }
  [[nodiscard]] bool held(BrickId b) const { return !holders_[b.index()].empty(); }
  // The next frame's estimates of jobs(), in leaf order (the frame's measured costs).
  void set_estimates(std::span<const double> costs) { forest_.set_estimates(costs); }

 private:
  JobForest forest_;
  FrameScheduleSetup setup_;
  std::vector<std::vector<DeviceId>> holders_;
  std::vector<std::pair<std::uint64_t, std::int32_t>> order_;  // (render order key, job)
  JobSet set_;
  ScheduleWorkspace workspace_;
  std::vector<std::int32_t> fill_;
  FrameSchedule plan_;
};

}  // namespace brickyard
