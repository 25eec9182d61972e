// The job kernels' thread shapes: names, and that every shape's thread order covers its block exactly once.
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "gpu/raycaster.hpp"
#include "gpu/thread_order.hpp"

namespace brickyard::gpu {
namespace {

TEST(KernelShape, EveryCompiledShapeIsNamedAndParsedBack) {
  EXPECT_EQ(to_string(kKernelShapes[0]), "8x16");
  EXPECT_EQ(to_string(KernelShape{16, 16, true}), "16x16-morton");
  for (const KernelShape& s : kKernelShapes) EXPECT_EQ(parse_kernel_shape(to_string(s)), s);
}

TEST(KernelShape, AnUnknownNameIsRefusedListingTheCompiledOnes) {
  try {
    parse_kernel_shape("7x7");
    FAIL() << "7x7 accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("expected one of 8x16, 8x16-morton, ", 0), 0u) << m;
    EXPECT_NE(m.find(", got '7x7'"), std::string::npos) << m;
  }
  EXPECT_THROW(parse_kernel_shape("8x16 "), std::invalid_argument);
  EXPECT_THROW(parse_kernel_shape(""), std::invalid_argument);
}

TEST(KernelShape, BlocksAreWholeWarpsWithinTheHardwareLimit) {
  for (const KernelShape& s : kKernelShapes) {
    const int threads = s.block_x * s.block_y;
    EXPECT_EQ(threads % 32, 0) << to_string(s);
    EXPECT_LE(threads, 1024) << to_string(s);
  }
}

template <int BX, int BY, bool Morton>
void expect_bijection() {
  std::set<std::pair<int, int>> seen;
  for (int t = 0; t < BX * BY; ++t) {
    int x = -1, y = -1;
    thread_pixel<BX, BY, Morton>(t, x, y);
    ASSERT_TRUE(x >= 0 && x < BX && y >= 0 && y < BY) << BX << "x" << BY << " thread " << t;
    seen.insert({x, y});
  }
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(BX * BY)) << BX << "x" << BY << (Morton ? "-morton" : "");
}

TEST(ThreadPixel, EveryShapeCoversItsBlockOnce) {
  expect_bijection<8, 16, false>();
  expect_bijection<8, 16, true>();
  expect_bijection<16, 8, false>();
  expect_bijection<32, 4, false>();
  expect_bijection<4, 32, false>();
  expect_bijection<16, 16, true>();
  expect_bijection<8, 8, true>();
  expect_bijection<32, 8, false>();
  expect_bijection<32, 32, true>();
}

TEST(ThreadPixel, MortonOrderGivesEveryWarpASquareOrTwoWhereTheBlockAllows) {
  // 8 × 8: lanes 0–31 interleave x and y bits: x in [0, 8), y in [0, 4); quads are 2 × 2.
  for (int warp = 0; warp < 2; ++warp) {
    int x0 = 99, x1 = -1, y0 = 99, y1 = -1;
    for (int lane = 0; lane < 32; ++lane) {
      int x, y;
      thread_pixel<8, 8, true>(warp * 32 + lane, x, y);
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      if (lane % 4 == 0) {
        int qx, qy;
        thread_pixel<8, 8, true>(warp * 32 + lane + 3, qx, qy);
        EXPECT_EQ(qx, x + 1);
        EXPECT_EQ(qy, y + 1);
      }
    }
    EXPECT_EQ(x1 - x0 + 1, 8);
    EXPECT_EQ(y1 - y0 + 1, 4);
    EXPECT_EQ(y0, 4 * warp);
  }
  int x, y;
  thread_pixel<8, 16, false>(13, x, y);  // x fastest: thread 13 of an 8-wide block is (5, 1)
  EXPECT_EQ(x, 5);
  EXPECT_EQ(y, 1);
}

}  // namespace
}  // namespace brickyard::gpu
