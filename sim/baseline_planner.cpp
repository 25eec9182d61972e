#include "sim/baseline_planner.hpp"

#include <stdexcept>
#include <utility>

#include "core/cost_model.hpp"
#include "core/job_tree.hpp"
#include "sim/frame_schedule.hpp"

namespace brickyard {

BaselinePlanner::BaselinePlanner(const BrickGrid& grid, int voxel_bytes, BaselineSetup setup)
    : grid_(grid),
      voxel_bytes_(voxel_bytes),
      setup_(std::move(setup)),
      devices_(static_cast<int>(setup_.capacity.size())) {
  const int bricks = grid.brick_count();
  switch (setup_.kind) {
    case BaselineKind::none:
      throw std::invalid_argument("policy.baseline: expected a baseline, got none");
    case BaselineKind::round_robin:
    case BaselineKind::lpt:  // DIY's default assigner is round robin; lpt moves bricks from there
      owner_ = round_robin_owners(bricks, setup_.capacity);
      break;
    case BaselineKind::contiguous:
      owner_ = contiguous_owners(bricks, setup_.capacity);
      break;
    case BaselineKind::random: {
      Rng rng(setup_.seed);
      owner_ = random_owners(bricks, setup_.capacity, rng);
      break;
    }
    case BaselineKind::replicated:
      start_ = setup_.redundant;
      holders_ = holders_of(start_, bricks);
      break;
    case BaselineKind::equalizer:
      windows_ = equalizer_windows(bricks, setup_.capacity);
      bounds_ = equalizer_even_bounds(bricks, devices_);
      start_ = distribution_of_windows(windows_, bricks);
      break;
  }
  if (!owner_.empty() || bricks == 0) {
    if (setup_.kind != BaselineKind::replicated && setup_.kind != BaselineKind::equalizer) {
      start_ = distribution_of_owners(owner_, devices_);
    }
  }
  estimate_.assign(static_cast<std::size_t>(bricks), kInitialEstimateMs);
  per_device_.resize(static_cast<std::size_t>(devices_));
}

void BaselinePlanner::add_job(std::int32_t device, double cost_ms, double pixels, std::int32_t upload) {
  const double speed = setup_.speeds.empty() ? 1.0 : setup_.speeds[static_cast<std::size_t>(device)];
  FrameJob job;
  job.render = SimTime::from_ms(cost_ms / speed);
  job.pixels = static_cast<std::int64_t>(pixels + 0.5);
  job.upload = upload;
  per_device_[static_cast<std::size_t>(device)].push_back(job);
}

void BaselinePlanner::plan(const Camera& camera, double pixel_scale, CostSource& source, bool footprints,
                           FramePlan& plan) {
  const auto bricks = static_cast<std::size_t>(grid_.brick_count());
  cost_.resize(bricks);
  pixels_.assign(bricks, 0.0);
  for (std::size_t b = 0; b < bricks; ++b) {
    const JobBox box{BrickId(static_cast<std::int32_t>(b))};
    cost_[b] = source.job_cost_ms(box);
    if (footprints) {
      pixels_[b] =
          static_cast<double>(screen_footprint(camera, to_world(job_voxels(grid_, box)), pixel_scale).pixels());
    }
  }
  for (auto& jobs : per_device_) jobs.clear();
  plan.uploads.clear();
  decisions_ = 0;
  moved_ = 0;

  switch (setup_.kind) {
    case BaselineKind::none:
      break;
    case BaselineKind::round_robin:
    case BaselineKind::contiguous:
    case BaselineKind::random:
      for (std::size_t b = 0; b < bricks; ++b) add_job(owner_[b].value(), cost_[b], pixels_[b], -1);
      break;
    case BaselineKind::replicated:
      // OSPRay shares a region's tiles round robin among the ranks that hold it: each renders an even share.
      for (std::size_t b = 0; b < bricks; ++b) {
        const auto k = static_cast<double>(holders_[b].size());
        for (const DeviceId d : holders_[b]) add_job(d.value(), cost_[b] / k, pixels_[b] / k, -1);
      }
      break;
    case BaselineKind::lpt: {
      std::vector<DeviceId> next = lpt_owners(estimate_, owner_, setup_.capacity, setup_.speeds);
      decisions_ = static_cast<std::int64_t>(bricks);
      // Bricks that stay first (in id order), then the moved ones, each waiting for its transfer.
      for (std::size_t b = 0; b < bricks; ++b) {
        if (next[b] == owner_[b]) add_job(next[b].value(), cost_[b], pixels_[b], -1);
      }
      for (std::size_t b = 0; b < bricks; ++b) {
        if (next[b] == owner_[b]) continue;
        const auto u = static_cast<std::int32_t>(plan.uploads.size());
        plan.uploads.push_back(
            FrameUpload{next[b].value(), grid_.device_bytes(BrickId(static_cast<std::int32_t>(b)), voxel_bytes_)});
        add_job(next[b].value(), cost_[b], pixels_[b], u);
        ++moved_;
      }
      owner_ = std::move(next);
      break;
    }
    case BaselineKind::equalizer:
      decisions_ = devices_;
      for (const BrickShare& s : equalizer_shares(bounds_)) {
        add_job(s.device.value(), cost_[s.brick.index()] * s.fraction, pixels_[s.brick.index()] * s.fraction, -1);
      }
      break;
  }

  plan.device_offset.assign(static_cast<std::size_t>(devices_) + 1, 0);
  plan.jobs.clear();
  for (std::size_t d = 0; d < per_device_.size(); ++d) {
    plan.jobs.insert(plan.jobs.end(), per_device_[d].begin(), per_device_[d].end());
    plan.device_offset[d + 1] = static_cast<std::int32_t>(plan.jobs.size());
  }
}

void BaselinePlanner::observe(const FrameOutcome& outcome) {
  if (setup_.kind == BaselineKind::lpt) estimate_ = cost_;
  if (setup_.kind == BaselineKind::equalizer) {
    std::vector<double> time;
    time.reserve(outcome.busy.size());
    for (const SimTime t : outcome.busy) time.push_back(t.ms());
    bounds_ = equalizer_rebalance(bounds_, time, setup_.speeds, windows_, setup_.damping);
  }
}

}  // namespace brickyard
