#pragma once
// Volume and brick grid: equal cubes of s³ voxels (edge bricks may be smaller), one ghost voxel on each side.
#include <array>
#include <cstdint>
#include <vector>

#include "core/ids.hpp"
#include "core/vec3.hpp"

namespace brickyard {

struct Extent3 {
  std::int64_t x{0}, y{0}, z{0};
  constexpr std::int64_t operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
  constexpr std::int64_t volume() const { return x * y * z; }
  friend constexpr bool operator==(Extent3, Extent3) = default;
};

// Integer voxel box [lo, hi) per axis.
struct VoxelBox {
  std::array<std::int64_t, 3> lo{}, hi{};
  constexpr std::int64_t extent(int axis) const { return hi[axis] - lo[axis]; }
  constexpr std::int64_t voxels() const { return extent(0) * extent(1) * extent(2); }
  friend constexpr bool operator==(const VoxelBox&, const VoxelBox&) = default;
};

// Brick coordinates in the grid; brick id = i + gx * (j + gy * k).
struct BrickCoord {
  std::int32_t i{0}, j{0}, k{0};
  friend constexpr bool operator==(BrickCoord, BrickCoord) = default;
};

class BrickGrid {
 public:
  // Throws std::invalid_argument naming the value when a dimension or the brick size is < 1.
  BrickGrid(Extent3 volume, std::int64_t brick_size);

  [[nodiscard]] Extent3 volume() const { return volume_; }
  [[nodiscard]] std::int64_t brick_size() const { return brick_size_; }
  [[nodiscard]] std::array<std::int32_t, 3> counts() const { return counts_; }
  [[nodiscard]] std::int32_t brick_count() const { return counts_[0] * counts_[1] * counts_[2]; }

  [[nodiscard]] BrickCoord coord(BrickId id) const;
  [[nodiscard]] BrickId id(BrickCoord c) const;
  // The brick's own voxels, without ghost voxels.
  [[nodiscard]] VoxelBox voxels(BrickId id) const;
  // Bytes the brick takes on a device: (extent + 2 ghost voxels) per axis × bytes per voxel.
  [[nodiscard]] std::int64_t device_bytes(BrickId id, int voxel_bytes) const;
  // Largest device_bytes over all bricks (the brick that decides how many fit).
  [[nodiscard]] std::int64_t max_device_bytes(int voxel_bytes) const;
  // Euclidean distance between brick-grid coordinates (Eq. 1's |b0 - b1|).
  [[nodiscard]] double grid_distance(BrickId a, BrickId b) const;

 private:
  Extent3 volume_;
  std::int64_t brick_size_;
  std::array<std::int32_t, 3> counts_{};
};

// How many bricks of `brick_bytes` fit on a device of `memory_bytes` after `reserve_bytes` are kept for
// images and the runtime. Throws std::invalid_argument when not even one fits.
int bricks_per_device(std::int64_t memory_bytes, std::int64_t reserve_bytes, std::int64_t brick_bytes);

constexpr std::int64_t mib(std::int64_t n) { return n * 1024 * 1024; }

}  // namespace brickyard
