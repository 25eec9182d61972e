#include "core/job_tree.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace brickyard {

namespace {

constexpr int max_supported_depth = 32;  // per-axis indices are 32 bits

// floor(i·E / 2^l) without overflow: with E = q·2^l + r, i·E / 2^l = i·q + i·r / 2^l and i, r < 2^l ≤ 2^32.
std::int64_t dyadic_offset(std::int64_t extent, int level, std::uint32_t index) {
  const auto e = static_cast<std::uint64_t>(extent);
  const std::uint64_t q = e >> level;
  const std::uint64_t r = e & ((std::uint64_t{1} << level) - 1);
  return static_cast<std::int64_t>(index * q + ((index * r) >> level));
}

VoxelBox sub_box(const VoxelBox& brick, const JobBox& job) {
  VoxelBox box;
  for (int a = 0; a < 3; ++a) {
    const std::int64_t e = brick.extent(a);
    box.lo[a] = brick.lo[a] + dyadic_offset(e, job.level[a], job.index[a]);
    box.hi[a] = brick.lo[a] + dyadic_offset(e, job.level[a], job.index[a] + 1);
  }
  return box;
}

// The two boxes of one split (low half first), cut where the dyadic rule puts the cut.
std::array<VoxelBox, 2> halve(const VoxelBox& brick, const VoxelBox& box, const JobBox& low_half, int axis) {
  const std::int64_t cut =
      brick.lo[axis] + dyadic_offset(brick.extent(axis), low_half.level[axis], low_half.index[axis] + 1);
  std::array<VoxelBox, 2> halves{box, box};
  halves[0].hi[axis] = cut;
  halves[1].lo[axis] = cut;
  return halves;
}

// Whether `a` (earlier in leaf order) and `b` are the two halves of one box; sets the axis they were cut along.
bool are_siblings(const JobBox& a, const JobBox& b, int& axis) {
  if (a.brick != b.brick || a.level != b.level) return false;
  axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (a.index[k] == b.index[k]) continue;
    if (axis >= 0) return false;
    axis = k;
  }
  return axis >= 0 && (a.index[axis] & 1U) == 0 && b.index[axis] == a.index[axis] + 1;
}

// Shortest round-trip form: std::to_string would print 1e-12 as 0.000000.
std::string number(double v) {
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return {buf.data(), result.ptr};
}

}  // namespace

VoxelBox job_voxels(const BrickGrid& grid, const JobBox& job) { return sub_box(grid.voxels(job.brick), job); }

int split_axis(const VoxelBox& box, Vec3 view_dir) {
  int best = 0;
  for (int a = 1; a < 3; ++a) {
    const std::int64_t e = box.extent(a), eb = box.extent(best);
    if (e > eb || (e == eb && std::abs(view_dir[a]) > std::abs(view_dir[best]))) best = a;
  }
  return best;
}

std::array<JobBox, 2> split_job(const JobBox& job, int axis) {
  std::array<JobBox, 2> halves{job, job};
  for (int h = 0; h < 2; ++h) {
    halves[h].level[axis] = static_cast<std::uint8_t>(job.level[axis] + 1);
    halves[h].index[axis] = 2 * job.index[axis] + static_cast<std::uint32_t>(h);
  }
  return halves;
}

double split_threshold(double total_estimated_cost, int devices, int max_copies, double r) {
  if (devices < 1)
    throw std::invalid_argument("split threshold: devices: expected >= 1, got " + std::to_string(devices));
  if (!std::isfinite(total_estimated_cost) || total_estimated_cost < 0) {
    throw std::invalid_argument("split threshold: total estimated cost: expected finite >= 0, got " +
                                number(total_estimated_cost));
  }
  if (std::isnan(r) || r < 0) throw std::invalid_argument("split threshold: r: expected >= 0, got " + number(r));
  const double b = max_copies > 1 ? static_cast<double>(max_copies) : 1.0;
  return std::max(total_estimated_cost / (static_cast<double>(devices) * b * b), r);
}

bool can_split(const VoxelBox& box, int depth, int axis, const SplitLimits& limits) {
  return depth < limits.max_depth && box.extent(axis) / 2 >= limits.min_edge;
}

JobForest::JobForest(const BrickGrid& grid, double initial_estimate) : grid_(grid) {
  if (!std::isfinite(initial_estimate) || initial_estimate < 0) {
    throw std::invalid_argument("initial job estimate: expected a finite cost >= 0, got " + number(initial_estimate));
  }
  const auto bricks = static_cast<std::size_t>(grid.brick_count());
  leaves_.reserve(bricks);
  next_.reserve(bricks);
  for (std::size_t b = 0; b < bricks; ++b) {
    Job root;
    root.box.brick = BrickId(static_cast<std::int32_t>(b));
    root.estimate = initial_estimate;
    leaves_.push_back(root);
  }
  total_ = initial_estimate * static_cast<double>(bricks);
}

JobForest::UpdateStats JobForest::update(double a, Vec3 view_dir, const SplitLimits& limits) {
  if (std::isnan(a) || a < 0) throw std::invalid_argument("split threshold a: expected >= 0, got " + number(a));
  if (limits.max_depth < 0 || limits.max_depth > max_supported_depth) {
    throw std::invalid_argument("max depth: expected 0.." + std::to_string(max_supported_depth) + ", got " +
                                std::to_string(limits.max_depth));
  }
  if (limits.min_edge < 1) {
    throw std::invalid_argument("min edge: expected >= 1, got " + std::to_string(limits.min_edge));
  }
  UpdateStats stats;
  next_.clear();
  for (const Job& leaf : leaves_) {
    // A leaf that is not split goes straight to the merge step; one that is, splits recursively first.
    if (leaf.estimate > a) {
      split_or_keep(leaf, job_voxels(grid_, leaf.box), a, view_dir, limits, stats);
    } else {
      push_merging(leaf, a, stats);
    }
  }
  leaves_.swap(next_);
  return stats;
}

void JobForest::split_or_keep(const Job& job, const VoxelBox& box, double a, Vec3 view_dir, const SplitLimits& limits,
                              UpdateStats& stats) {
  const int axis = split_axis(box, view_dir);
  if (job.estimate <= a || !can_split(box, job.box.depth(), axis, limits)) {
    push_merging(job, a, stats);
    return;
  }
  ++stats.splits;
  const std::array<JobBox, 2> halves = split_job(job.box, axis);
  const std::array<VoxelBox, 2> boxes = halve(grid_.voxels(job.box.brick), box, halves[0], axis);
  const double half = job.estimate * 0.5;
  split_or_keep({halves[0], half}, boxes[0], a, view_dir, limits, stats);
  split_or_keep({halves[1], half}, boxes[1], a, view_dir, limits, stats);
}

// Appends a leaf, merging it with its left sibling while their sum is ≤ a. One left-to-right pass reaches the merge
// fixed point: a merged parent's left sibling is checked at once, its right sibling when that arrives (after its own
// subtree has merged). Siblings made by this frame's split sum to their parent's estimate (> a) and stay apart.
void JobForest::push_merging(Job job, double a, UpdateStats& stats) {
  int axis = 0;
  while (!next_.empty() && are_siblings(next_.back().box, job.box, axis) && next_.back().estimate + job.estimate <= a) {
    job.estimate += next_.back().estimate;
    job.box = next_.back().box;
    job.box.level[axis] = static_cast<std::uint8_t>(job.box.level[axis] - 1);
    job.box.index[axis] >>= 1;
    next_.pop_back();
    ++stats.merges;
  }
  next_.push_back(job);
}

void JobForest::set_estimates(std::span<const double> costs) {
  if (costs.size() != leaves_.size()) {
    throw std::invalid_argument("job estimates: expected " + std::to_string(leaves_.size()) +
                                " costs (one per job), got " + std::to_string(costs.size()));
  }
  // Neumaier summation: the total feeds Eq. 2 every frame and must not depend on how many jobs there are.
  double sum = 0, compensation = 0;
  for (std::size_t j = 0; j < costs.size(); ++j) {
    if (!std::isfinite(costs[j]) || costs[j] < 0) {
      throw std::invalid_argument("job estimates[" + std::to_string(j) + "]: expected a finite cost >= 0, got " +
                                  number(costs[j]));
    }
  }
  for (std::size_t j = 0; j < costs.size(); ++j) {
    leaves_[j].estimate = costs[j];
    const double t = sum + costs[j];
    compensation += std::abs(sum) >= costs[j] ? (sum - t) + costs[j] : (costs[j] - t) + sum;
    sum = t;
  }
  total_ = sum + compensation;
}

}  // namespace brickyard
