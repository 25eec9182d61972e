#include "sim/frame_schedule.hpp"

#include <algorithm>
#include <bit>
#include <utility>

namespace brickyard {

FrameScheduleSetup frame_schedule_setup(const SimConfig& config, int copies) {
  FrameScheduleSetup s;
  s.scheduler = config.policy.scheduler;
  s.problem.devices = config.cluster.devices;
  s.split = splits_jobs(config.policy.variant);
  s.copies = copies;
  s.r_ms = config.policy.r_ms;
  s.limits = config.policy.limits;
  return s;
}

FrameScheduler::FrameScheduler(const BrickGrid& grid, FrameScheduleSetup setup,
                               std::vector<std::vector<DeviceId>> holders)
    : forest_(grid, kInitialEstimateMs), setup_(std::move(setup)), holders_(std::move(holders)) {
  plan_.device_offset.resize(static_cast<std::size_t>(setup_.problem.devices) + 1);
}

const FrameSchedule& FrameScheduler::plan(Vec3 view_dir) {
  plan_.stats = {};
  if (setup_.split) {
    const double a = split_threshold(forest_.total_estimate(), setup_.problem.devices, setup_.copies, setup_.r_ms);
    plan_.stats = forest_.update(a, view_dir, setup_.limits);
  }
  const std::span<const Job> jobs = forest_.leaves();
  const std::size_t n = jobs.size();

  // One integer key per job: the bits of a non-negative double order like the double, so 2^63 - 1 - bits orders it
  // descending; the top bit puts the jobs that wait for an upload last. The greedy scheduler sorts by estimate
  // itself; given them sorted, it sorts fast.
  order_.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const auto bits = std::bit_cast<std::uint64_t>(jobs[j].estimate);
    const std::uint64_t upload_last = held(jobs[j].box.brick) ? 0 : std::uint64_t{1} << 63;
    order_[j] = {upload_last | (std::uint64_t{0x7FFF'FFFF'FFFF'FFFF} - bits), static_cast<std::int32_t>(j)};
  }
  std::sort(order_.begin(), order_.end());
  plan_.job_of.resize(n);
  set_.clear();
  for (std::size_t k = 0; k < n; ++k) {
    plan_.job_of[k] = order_[k].second;
    const Job& job = jobs[static_cast<std::size_t>(order_[k].second)];
    set_.add(job.estimate, holders_[job.box.brick.index()], job.box.brick);
  }
  const auto start = std::chrono::steady_clock::now();
  schedule(setup_.scheduler, setup_.problem, set_, workspace_, plan_.schedule);
  plan_.schedule_wall = std::chrono::steady_clock::now() - start;

  // Device-major slots, each device's positions ascending.
  std::vector<std::int32_t>& offset = plan_.device_offset;
  std::fill(offset.begin(), offset.end(), 0);
  for (std::size_t k = 0; k < n; ++k) ++offset[plan_.schedule.device_of_job[k].index() + 1];
  for (std::size_t d = 0; d + 1 < offset.size(); ++d) offset[d + 1] += offset[d];
  fill_.assign(offset.begin(), offset.end() - 1);
  plan_.by_device.resize(n);
  plan_.slot_of.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t slot = fill_[plan_.schedule.device_of_job[k].index()]++;
    plan_.by_device[static_cast<std::size_t>(slot)] = static_cast<std::int32_t>(k);
    plan_.slot_of[k] = slot;
  }
  return plan_;
}

}  // namespace brickyard
