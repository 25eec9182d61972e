#pragma once
// Job trees (Sec. 5.1): one binary tree of dyadic sub-boxes per brick, split where the estimate exceeds a,
// merged where a sibling pair's sum no longer does (Eq. 2).
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/ids.hpp"
#include "core/vec3.hpp"

namespace brickyard {

// A job's identity, independent of the frame: the brick and its dyadic sub-box (levels and indices per axis).
// Along axis a the box covers [lo + floor(i·E/2^l), lo + floor((i+1)·E/2^l)) of the brick's extent E, so the two
// halves of a box tile it exactly for any E (odd ones included) and a box's voxels depend only on its identity.
struct JobBox {
  BrickId brick{0};
  std::array<std::uint8_t, 3> level{0, 0, 0};
  std::array<std::uint32_t, 3> index{0, 0, 0};
  [[nodiscard]] int depth() const { return level[0] + level[1] + level[2]; }
  friend constexpr bool operator==(const JobBox&, const JobBox&) = default;
};

// The voxels a job box covers inside its brick (brick box without ghost voxels).
VoxelBox job_voxels(const BrickGrid& grid, const JobBox& job);
// The axis the split rule halves: the longest edge (it minimises the halves' diagonal); on a tie, the tied axis most
// aligned with view_dir (largest |component|); on a further tie, the lowest axis.
int split_axis(const VoxelBox& box, Vec3 view_dir);
// The two halves of a job box along `axis`: level + 1, indices 2i (low half) and 2i + 1 (high half).
std::array<JobBox, 2> split_job(const JobBox& job, int axis);

// Eq. 2: a = max(total_cost / (devices · b²), r). b = max copies of any brick (≥ 1 is used). Throws
// std::invalid_argument for devices < 1, a negative or non-finite total, or a negative or NaN r.
double split_threshold(double total_estimated_cost, int devices, int max_copies, double r);

struct SplitLimits {
  int max_depth{6};          // total levels below the brick (sum over the axes), 0..32
  std::int64_t min_edge{8};  // a box is split only if both halves are at least this many voxels long on the split
                             // axis (edges it does not cut are left as they are); >= 1
};

// Whether the split rule may halve `box` (a job box of total depth `depth`) along `axis` under `limits`. The split
// rule always uses split_axis(); trace enumeration asks this for every tied axis.
bool can_split(const VoxelBox& box, int depth, int axis, const SplitLimits& limits);

struct Job {
  JobBox box;
  double estimate{0};  // estimated cost (same unit as the costs fed in)
};

// Every brick's tree, kept as its leaves only: brick by brick (ascending id), each brick's leaves depth first with
// the low half before the high half. Two leaves are siblings exactly when they are adjacent in that order and form
// the two halves of one box, so no inner nodes need to be stored. Holds no reference to the grid it was built from.
class JobForest {
 public:
  // One root job per brick, estimate `initial_estimate` each (the first frame's "all equal"). Throws
  // std::invalid_argument for a negative or non-finite estimate.
  JobForest(const BrickGrid& grid, double initial_estimate);

  // Split phase then merge phase with threshold a (Sec. 5.1). Split: every leaf with estimate > a is halved along
  // split_axis(view_dir), each half getting half the estimate, recursively, unless can_split() forbids it. Merge:
  // every sibling pair of leaves whose summed estimate ≤ a becomes its parent with the sum, recursively. Afterwards
  // no leaf exceeds a unless it may not split, and no sibling pair sums to ≤ a. Halves just made are never merged
  // (their sum is the parent's, > a). Reuses its buffers: no allocation once the leaf count has peaked.
  // Throws std::invalid_argument for a negative or NaN a or limits out of range.
  struct UpdateStats {
    int splits{0};
    int merges{0};
  };
  UpdateStats update(double a, Vec3 view_dir, const SplitLimits& limits);

  // The current leaves in the fixed order above. leaves() is valid until the next update().
  [[nodiscard]] std::span<const Job> leaves() const { return leaves_; }
  [[nodiscard]] std::vector<Job> jobs() const { return leaves_; }
  void jobs(std::vector<Job>& out) const { out.assign(leaves_.begin(), leaves_.end()); }
  [[nodiscard]] std::size_t job_count() const { return leaves_.size(); }
  // The sum of the estimates last set (compensated), which split and merge conserve (halving is exact; merging a
  // pair rounds once).
  [[nodiscard]] double total_estimate() const { return total_; }

  // Set the estimates of the current leaves, in the order leaves() lists them (the frame's measured costs become
  // the next frame's estimates). Throws std::invalid_argument for a wrong count or a negative or non-finite cost.
  void set_estimates(std::span<const double> costs);

 private:
  void split_or_keep(const Job& job, const VoxelBox& box, double a, Vec3 view_dir, const SplitLimits& limits,
                     UpdateStats& stats);
  void push_merging(Job job, double a, UpdateStats& stats);

  BrickGrid grid_;
  std::vector<Job> leaves_;
  std::vector<Job> next_;  // update() builds the new leaves here, then swaps
  double total_{0};
};

}  // namespace brickyard
