#include <gtest/gtest.h>

#include <stdexcept>

#include "core/brick_grid.hpp"

namespace brickyard {
namespace {

TEST(BrickGrid, The1024CubeIn352BricksIsThreeByThreeByThreeWithA320EdgeBrick) {
  const BrickGrid g({1024, 1024, 1024}, 352);
  EXPECT_EQ(g.counts(), (std::array<std::int32_t, 3>{3, 3, 3}));
  EXPECT_EQ(g.brick_count(), 27);
  EXPECT_EQ(g.voxels(BrickId(0)).extent(0), 352);
  EXPECT_EQ(g.voxels(BrickId(2)).extent(0), 320);
  EXPECT_EQ(g.voxels(BrickId(2)).hi[0], 1024);
}

TEST(BrickGrid, BricksTileTheVolumeExactly) {
  const BrickGrid g({100, 37, 64}, 16);
  std::int64_t total = 0;
  for (int b = 0; b < g.brick_count(); ++b) total += g.voxels(BrickId(b)).voxels();
  EXPECT_EQ(total, 100 * 37 * 64);
}

TEST(BrickGrid, IdAndCoordinateAreInverse) {
  const BrickGrid g({50, 70, 90}, 16);
  for (int b = 0; b < g.brick_count(); ++b) EXPECT_EQ(g.id(g.coord(BrickId(b))), BrickId(b));
}

TEST(BrickGrid, DeviceBytesCountOneGhostVoxelOnEachSide) {
  const BrickGrid g({1024, 1024, 1024}, 352);
  EXPECT_EQ(g.device_bytes(BrickId(0), 2), 354LL * 354 * 354 * 2);
  EXPECT_EQ(g.device_bytes(BrickId(26), 2), 322LL * 322 * 322 * 2);
  EXPECT_EQ(g.max_device_bytes(2), 354LL * 354 * 354 * 2);
}

TEST(BrickGrid, GridDistanceIsEuclideanInBrickCoordinates) {
  const BrickGrid g({30, 30, 30}, 10);
  EXPECT_DOUBLE_EQ(g.grid_distance(g.id({0, 0, 0}), g.id({2, 2, 1})), 3.0);
}

TEST(BrickGrid, ANonPositiveSizeIsRefusedWithTheValue) {
  EXPECT_THROW(BrickGrid({0, 10, 10}, 4), std::invalid_argument);
  EXPECT_THROW(BrickGrid({10, 10, 10}, 0), std::invalid_argument);
}

TEST(BricksPerDevice, TheGtx285GigabyteHoldsTenPaperBricksAfterTheReserve) {
  const BrickGrid g({1024, 1024, 1024}, 352);
  EXPECT_EQ(bricks_per_device(mib(1024), mib(128), g.max_device_bytes(2)), 10);
}

TEST(BricksPerDevice, AMemoryTooSmallForOneBrickIsAnError) {
  EXPECT_THROW(bricks_per_device(mib(64), mib(32), mib(40)), std::invalid_argument);
}

}  // namespace
}  // namespace brickyard
