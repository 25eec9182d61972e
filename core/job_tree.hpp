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
// Along axis a the box covers [lo + floor(i·E/2^l), lo + floor((i+1)·E/2^l)) of the brick's extent E.
struct JobBox {
  BrickId brick{0};
  std::array<std::uint8_t, 3> level{0, 0, 0};
  std::array<std::uint32_t, 3> index{0, 0, 0};
  [[nodiscard]] int depth() const { return level[0] + level[1] + level[2]; }
  friend constexpr bool operator==(const JobBox&, const JobBox&) = default;
};

// The voxels a job box covers inside its brick (brick box without ghost voxels).
VoxelBox job_voxels(const BrickGrid& grid, const JobBox& job);
// The axis the split rule halves: the longest edge; on a tie, the tied axis most aligned with view_dir
// (largest |component|); on a further tie, the lowest axis.
int split_axis(const VoxelBox& box, Vec3 view_dir);
// The two halves of a job box along `axis`.
std::array<JobBox, 2> split_job(const JobBox& job, int axis);

// Eq. 2: a = max(total_cost / (devices · b²), r). b = max copies of any brick (≥ 1 is used).
double split_threshold(double total_estimated_cost, int devices, int max_copies, double r);

struct SplitLimits {
  int max_depth{6};         // total levels below the brick
  std::int64_t min_edge{8}; // a box is split only if both halves keep an edge of at least this many voxels
};

struct Job {
  JobBox box;
  double estimate{0};  // estimated cost (same unit as the costs fed in)
};

// Every brick's tree. Leaves are the jobs of the frame.
class JobForest {
 public:
  // One root job per brick, estimate `initial_estimate` each (the first frame's "all equal").
  JobForest(const BrickGrid& grid, double initial_estimate);

  // Split phase then merge phase with threshold a; view_dir breaks split-axis ties. Returns the number of
  // splits and merges done.
  struct UpdateStats { int splits{0}; int merges{0}; };
  UpdateStats update(double a, Vec3 view_dir, const SplitLimits& limits);

  // The current leaves, brick by brick, depth-first (a fixed order).
  [[nodiscard]] std::vector<Job> jobs() const;
  [[nodiscard]] std::size_t job_count() const;
  [[nodiscard]] double total_estimate() const;

  // Set the estimates of the current leaves, in the order jobs() returns them (the frame's measured costs
  // become the next frame's estimates).
  void set_estimates(std::span<const double> costs);

 private:
  struct Node {
    JobBox box;
    double cost{0};
    std::int32_t parent{-1};
    std::int32_t child{-1};  // first child; second is child + 1; -1 for a leaf
  };
  const BrickGrid* grid_;
  std::vector<std::vector<Node>> trees_;  // per brick; node 0 is the root
};

}  // namespace brickyard
