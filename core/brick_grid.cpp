#include "core/brick_grid.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace brickyard {

BrickGrid::BrickGrid(Extent3 volume, std::int64_t brick_size) : volume_(volume), brick_size_(brick_size) {
  if (volume.x < 1 || volume.y < 1 || volume.z < 1) {
    throw std::invalid_argument("volume size: expected every dimension >= 1, got " + std::to_string(volume.x) + "," +
                                std::to_string(volume.y) + "," + std::to_string(volume.z));
  }
  if (brick_size < 1) throw std::invalid_argument("brick size: expected >= 1, got " + std::to_string(brick_size));
  for (int a = 0; a < 3; ++a) {
    const std::int64_t n = (volume[a] + brick_size - 1) / brick_size;
    if (n > (1 << 20)) throw std::invalid_argument("brick grid: more than 2^20 bricks along one axis");
    counts_[a] = static_cast<std::int32_t>(n);
  }
  if (static_cast<std::int64_t>(counts_[0]) * counts_[1] * counts_[2] > (std::int64_t{1} << 31) - 1) {
    throw std::invalid_argument("brick grid: more than 2^31 - 1 bricks");
  }
}

BrickCoord BrickGrid::coord(BrickId id) const {
  const std::int32_t v = id.value();
  return {v % counts_[0], (v / counts_[0]) % counts_[1], v / (counts_[0] * counts_[1])};
}

BrickId BrickGrid::id(BrickCoord c) const { return BrickId(c.i + counts_[0] * (c.j + counts_[1] * c.k)); }

VoxelBox BrickGrid::voxels(BrickId id) const {
  const BrickCoord c = coord(id);
  const std::array<std::int32_t, 3> idx{c.i, c.j, c.k};
  VoxelBox box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = idx[a] * brick_size_;
    box.hi[a] = std::min(box.lo[a] + brick_size_, volume_[a]);
  }
  return box;
}

std::int64_t BrickGrid::device_bytes(BrickId id, int voxel_bytes) const {
  const VoxelBox b = voxels(id);
  return (b.extent(0) + 2) * (b.extent(1) + 2) * (b.extent(2) + 2) * voxel_bytes;
}

std::int64_t BrickGrid::max_device_bytes(int voxel_bytes) const {
  // The first brick is never an edge brick on any axis that has more than one brick, so it is the largest.
  return device_bytes(BrickId(0), voxel_bytes);
}

double BrickGrid::grid_distance(BrickId a, BrickId b) const {
  const BrickCoord p = coord(a), q = coord(b);
  const double dx = p.i - q.i, dy = p.j - q.j, dz = p.k - q.k;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

int bricks_per_device(std::int64_t memory_bytes, std::int64_t reserve_bytes, std::int64_t brick_bytes) {
  if (brick_bytes <= 0) throw std::invalid_argument("brick bytes: expected > 0, got " + std::to_string(brick_bytes));
  const std::int64_t usable = memory_bytes - reserve_bytes;
  const std::int64_t n = usable > 0 ? usable / brick_bytes : 0;
  if (n < 1) {
    throw std::invalid_argument("device memory: expected room for at least one brick of " +
                                std::to_string(brick_bytes) + " bytes after a reserve of " +
                                std::to_string(reserve_bytes) + " bytes, got " + std::to_string(memory_bytes) +
                                " bytes");
  }
  if (n > (std::int64_t{1} << 31) - 1) return (1 << 30);
  return static_cast<int>(n);
}

}  // namespace brickyard
