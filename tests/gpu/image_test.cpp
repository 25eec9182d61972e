#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/rng.hpp"
#include "core/trace.hpp"
#include "gpu/image.hpp"
#include "gpu/ray_math.hpp"
#include "tests/support/temp_path.hpp"

namespace brickyard::gpu {
namespace {

// A 3 × 3 × 2 brick grid of 10-voxel bricks, some bricks split into halves and quarters.
std::vector<VoxelBox> grid_with_splits() {
  std::vector<VoxelBox> boxes;
  for (std::int64_t k = 0; k < 2; ++k) {
    for (std::int64_t j = 0; j < 3; ++j) {
      for (std::int64_t i = 0; i < 3; ++i) {
        const VoxelBox b{{10 * i, 10 * j, 10 * k}, {10 * i + 10, 10 * j + 10, 10 * k + 10}};
        if ((i + j + k) % 3 == 0) {
          boxes.push_back({b.lo, {b.lo[0] + 5, b.hi[1], b.hi[2]}});
          boxes.push_back({{b.lo[0] + 5, b.lo[1], b.lo[2]}, {b.hi[0], b.lo[1] + 5, b.hi[2]}});
          boxes.push_back({{b.lo[0] + 5, b.lo[1] + 5, b.lo[2]}, b.hi});
        } else {
          boxes.push_back(b);
        }
      }
    }
  }
  return boxes;
}

TEST(VisibilityOrder, EveryRayFromTheEyeMeetsTheBoxesInThatOrder) {
  const std::vector<VoxelBox> boxes = grid_with_splits();
  Rng rng(5);
  for (int e = 0; e < 200; ++e) {
    // Eyes outside, on planes, and inside the grid.
    const Vec3 eye{std::round(rng.uniform(-20, 50) * 2) / 2, std::round(rng.uniform(-20, 50) * 2) / 2,
                   std::round(rng.uniform(-20, 40) * 2) / 2};
    const std::vector<std::size_t> order = visibility_order(boxes, eye);
    ASSERT_EQ(order.size(), boxes.size());
    std::vector<std::size_t> rank(boxes.size());
    for (std::size_t r = 0; r < order.size(); ++r) rank[order[r]] = r;
    for (int r = 0; r < 50; ++r) {
      const V3<double> d{rng.normal(), rng.normal(), rng.normal()};
      std::vector<std::pair<double, std::size_t>> hits;
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        double t0, t1;
        const V3<double> lo{double(boxes[b].lo[0]), double(boxes[b].lo[1]), double(boxes[b].lo[2])};
        const V3<double> hi{double(boxes[b].hi[0]), double(boxes[b].hi[1]), double(boxes[b].hi[2])};
        if (ray_box(V3<double>{eye.x, eye.y, eye.z}, d, lo, hi, t0, t1)) hits.push_back({t0, b});
      }
      std::sort(hits.begin(), hits.end());
      for (std::size_t h = 1; h < hits.size(); ++h) {
        ASSERT_LT(rank[hits[h - 1].second], rank[hits[h].second]) << "eye " << eye.x << "," << eye.y << "," << eye.z;
      }
    }
  }
}

TEST(VisibilityOrder, RefusesOverlappingBoxes) {
  const std::vector<VoxelBox> boxes{{{0, 0, 0}, {10, 10, 10}}, {{5, 5, 5}, {15, 15, 15}}};
  EXPECT_THROW(visibility_order(boxes, Vec3{-5, -5, -5}), std::invalid_argument);
}

TEST(Composite, BlendsSubImagesFrontToBackInTheGivenOrder) {
  std::vector<SubImage> subs{{{0, 0, 1, 1}, {Pixel{0.5f, 0, 0, 0.5f}}},
                             {{0, 0, 2, 1}, {Pixel{0, 0.4f, 0, 0.4f}, Pixel{0, 0, 1, 1}}}};
  const std::vector<std::size_t> front_first{0, 1};
  const Image a = composite(2, 1, subs, front_first);
  EXPECT_FLOAT_EQ(a.pixels[0].r, 0.5f);
  EXPECT_FLOAT_EQ(a.pixels[0].g, 0.2f);
  EXPECT_FLOAT_EQ(a.pixels[0].a, 0.7f);
  EXPECT_FLOAT_EQ(a.pixels[1].b, 1.0f);
  const std::vector<std::size_t> back_first{1, 0};
  const Image b = composite(2, 1, subs, back_first);
  EXPECT_FLOAT_EQ(b.pixels[0].r, 0.3f);
  EXPECT_FLOAT_EQ(b.pixels[0].g, 0.4f);
}

std::uint32_t be32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return std::uint32_t{b[at]} << 24 | std::uint32_t{b[at + 1]} << 16 | std::uint32_t{b[at + 2]} << 8 | b[at + 3];
}

TEST(Png, IsAValidFileWhoseStoredBlocksHoldTheSrgbPixels) {
  Image img{300, 200, std::vector<Pixel>(300 * 200, Pixel{0, 0, 0, 0})};
  img.pixels[0] = {1, 0, 0, 1};
  img.pixels[299] = {0, 0.5f, 0, 0.5f};  // half opacity over a white background: linear 0.5 + 0.5 white
  const std::string path = test::unique_temp_path("brickyard_png_test.png").string();
  write_png(path, img, {1, 1, 1, 1});
  std::ifstream f(path, std::ios::binary);
  const std::vector<std::uint8_t> b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  ASSERT_GT(b.size(), 8u);
  EXPECT_EQ(std::vector<std::uint8_t>(b.begin(), b.begin() + 8),
            (std::vector<std::uint8_t>{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'}));
  std::vector<std::uint8_t> idat;
  std::size_t at = 8;
  std::vector<std::string> chunks;
  while (at + 12 <= b.size()) {
    const std::uint32_t len = be32(b, at);
    const std::string type(b.begin() + static_cast<std::ptrdiff_t>(at + 4),
                           b.begin() + static_cast<std::ptrdiff_t>(at + 8));
    chunks.push_back(type);
    const std::span<const std::uint8_t> body(b.data() + at + 4, len + 4);
    EXPECT_EQ(crc32(body), be32(b, at + 8 + len)) << type;
    if (type == "IHDR") {
      EXPECT_EQ(be32(b, at + 8), 300u);
      EXPECT_EQ(be32(b, at + 12), 200u);
    }
    if (type == "IDAT")
      idat.assign(b.begin() + static_cast<std::ptrdiff_t>(at + 8),
                  b.begin() + static_cast<std::ptrdiff_t>(at + 8 + len));
    at += 12 + len;
  }
  EXPECT_EQ(chunks, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
  // Decode the stored deflate blocks by hand.
  std::vector<std::uint8_t> raw;
  std::size_t p = 2;
  for (bool last = false; !last;) {
    last = idat[p] & 1;
    ASSERT_EQ(idat[p] & 6, 0) << "stored blocks only";
    const std::size_t len = idat[p + 1] | (idat[p + 2] << 8);
    ASSERT_EQ(len ^ 0xFFFF, static_cast<std::size_t>(idat[p + 3] | (idat[p + 4] << 8)));
    raw.insert(raw.end(), idat.begin() + static_cast<std::ptrdiff_t>(p + 5),
               idat.begin() + static_cast<std::ptrdiff_t>(p + 5 + len));
    p += 5 + len;
  }
  ASSERT_EQ(raw.size(), 200u * (1 + 3 * 300));
  std::uint32_t s1 = 1, s2 = 0;
  for (const std::uint8_t c : raw) {
    s1 = (s1 + c) % 65521;
    s2 = (s2 + s1) % 65521;
  }
  EXPECT_EQ(be32(idat, p), (s2 << 16) | s1);
  EXPECT_EQ(raw[0], 0);  // filter byte
  EXPECT_EQ((std::vector<std::uint8_t>{raw[1], raw[2], raw[3]}), (std::vector<std::uint8_t>{255, 0, 0}));
  EXPECT_EQ(raw[1 + 3 * 299], 188);  // sRGB of 0.5
  EXPECT_EQ(raw[2 + 3 * 299], 255);
  EXPECT_EQ(raw[1 + 3 * 300 + 1], 255);  // second row: white background
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace brickyard::gpu
