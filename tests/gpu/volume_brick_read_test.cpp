// Bricks read alone from volume files (gpu/volume.hpp read_brick, read_brick_bytes): each brick's ghosted voxels,
// clamped at the volume's border, against a formula the test writes the file from; and the files refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/brick_grid.hpp"
#include "gpu/volume.hpp"

namespace brickyard::gpu {
namespace {

namespace fs = std::filesystem;

// The voxel the tests write at (x, y, z): distinct everywhere in the volumes below.
std::int64_t formula(std::int64_t x, std::int64_t y, std::int64_t z) { return x + 7 * y + 13 * z; }

// 7x5x6 voxels in bricks of 3: 3x2x2 bricks, the last along each axis partial (1, 2 and 3 voxels).
constexpr Extent3 kExtent{7, 5, 6};

class TempFiles {
 public:
  TempFiles() : dir_(fs::path(testing::TempDir()) / ("brickyard_brick_read_" + std::to_string(::getpid()))) {
    fs::create_directories(dir_);
  }
  ~TempFiles() { fs::remove_all(dir_); }
  [[nodiscard]] std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Writes `header` and then the volume's voxels, as uint16 or float32 (the formula plus 0.5).
  std::string write(const std::string& name, VoxelType type, const std::string& header = {},
                    std::int64_t drop_bytes = 0) const {
    std::string bytes = header;
    for (std::int64_t z = 0; z < kExtent.z; ++z) {
      for (std::int64_t y = 0; y < kExtent.y; ++y) {
        for (std::int64_t x = 0; x < kExtent.x; ++x) {
          char v[4];
          if (type == VoxelType::uint16) {
            const auto u = static_cast<std::uint16_t>(formula(x, y, z));
            std::memcpy(v, &u, 2);
          } else {
            const float f = static_cast<float>(formula(x, y, z)) + 0.5f;
            std::memcpy(v, &f, 4);
          }
          bytes.append(v, static_cast<std::size_t>(voxel_bytes(type)));
        }
      }
    }
    bytes.resize(bytes.size() - static_cast<std::size_t>(drop_bytes));
    std::ofstream(path(name), std::ios::binary) << bytes;
    return path(name);
  }

 private:
  fs::path dir_;
};

std::int64_t clamp_to(std::int64_t i, std::int64_t n) { return std::clamp<std::int64_t>(i, 0, n - 1); }

// Every brick of the grid read alone: ghosted voxel (i, j, k) is the formula at (lo − 1 + i, …) clamped to the volume,
// in the file's type, and its value normalised as the texture reads it (v / 65535 for uint16).
void expect_every_brick_read(const std::string& path, VoxelType type) {
  const VolumeFile file = open_volume_file(path);
  ASSERT_EQ(file.extent, kExtent);
  ASSERT_EQ(file.type, type);
  const BrickGrid grid(kExtent, 3);
  ASSERT_EQ(grid.brick_count(), 12);
  const auto vb = static_cast<std::size_t>(voxel_bytes(type));
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    const VoxelBox box = grid.voxels(BrickId(b));
    const std::vector<std::uint8_t> bytes = read_brick_bytes(file, box);
    const BrickVoxels values = read_brick(file, box);
    EXPECT_EQ(values.box, box);
    const std::int64_t nx = box.extent(0) + 2, ny = box.extent(1) + 2, nz = box.extent(2) + 2;
    ASSERT_EQ(values.nx, nx);
    ASSERT_EQ(values.ny, ny);
    ASSERT_EQ(values.nz, nz);
    ASSERT_EQ(bytes.size(), static_cast<std::size_t>(nx * ny * nz) * vb) << "brick " << b;
    int wrong = 0;
    for (std::int64_t k = 0; k < nz; ++k) {
      for (std::int64_t j = 0; j < ny; ++j) {
        for (std::int64_t i = 0; i < nx; ++i) {
          const std::int64_t want =
              formula(clamp_to(box.lo[0] - 1 + i, kExtent.x), clamp_to(box.lo[1] - 1 + j, kExtent.y),
                      clamp_to(box.lo[2] - 1 + k, kExtent.z));
          const auto at = static_cast<std::size_t>(i + nx * (j + ny * k));
          double got = 0, normalised = 0;
          if (type == VoxelType::uint16) {
            std::uint16_t u;
            std::memcpy(&u, bytes.data() + 2 * at, 2);
            got = u;
            normalised = static_cast<double>(static_cast<float>(want) / 65535.0f);
          } else {
            float f;
            std::memcpy(&f, bytes.data() + 4 * at, 4);
            got = static_cast<double>(f) - 0.5;
            normalised = static_cast<double>(want) + 0.5;
          }
          if (got != static_cast<double>(want) ||
              static_cast<double>(values.at(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k))) !=
                  normalised) {
            ++wrong;
          }
        }
      }
    }
    EXPECT_EQ(wrong, 0) << "brick " << b << " of " << path;
  }
}

TEST(BrickRead, EveryBrickOfARawFileIsItsGhostedVoxelsClampedAtTheBorder) {
  const TempFiles files;
  expect_every_brick_read(files.write("v_7x5x6_uint16.raw", VoxelType::uint16), VoxelType::uint16);
}

TEST(BrickRead, EveryBrickOfAnAttachedAndADetachedNrrdIsReadPastItsHeader) {
  const TempFiles files;
  const std::string header =
      "NRRD0004\n# a comment\ntype: float\ndimension: 3\nsizes: 7 5 6\nencoding: raw\nendian: little\n\n";
  expect_every_brick_read(files.write("v.nrrd", VoxelType::float32, header), VoxelType::float32);
  files.write("data.bin", VoxelType::float32);
  std::ofstream(files.path("v.nhdr")) << "NRRD0004\ntype: float\ndimension: 3\nsizes: 7 5 6\nencoding: raw\n"
                                         "data file: data.bin\n";
  expect_every_brick_read(files.path("v.nhdr"), VoxelType::float32);
}

TEST(BrickRead, AVolumeOneVoxelThickRepeatsItsVoxelOnBothSides) {
  const TempFiles files;
  std::ofstream(files.path("v_1x1x1_uint8.raw"), std::ios::binary) << '\x2a';
  const std::vector<std::uint8_t> bytes =
      read_brick_bytes(open_volume_file(files.path("v_1x1x1_uint8.raw")), VoxelBox{{0, 0, 0}, {1, 1, 1}});
  EXPECT_EQ(bytes, std::vector<std::uint8_t>(27, 0x2a));
}

TEST(BrickRead, FilesOfTheWrongSizeAMissingFileAndAnUnknownNameAreRefusedNamingTheFile) {
  const TempFiles files;
  const auto refusal = [](const std::string& path) -> std::string {
    try {
      (void)open_volume_file(path);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no error)";
  };
  // 7·5·6 voxels of 2 bytes: 420 bytes, by hand.
  const std::string shorter = files.write("short_7x5x6_uint16.raw", VoxelType::uint16, {}, 1);
  EXPECT_EQ(refusal(shorter), shorter + ": expected 420 bytes of voxels, found 419");
  const std::string longer = files.write("long_7x5x6_uint16.raw", VoxelType::uint16, "xy");
  EXPECT_EQ(refusal(longer), longer + ": expected 420 bytes of voxels, found 422");
  // An attached NRRD whose voxels stop short.
  const std::string nrrd = files.write("v.nrrd", VoxelType::uint16,
                                       "NRRD0004\ntype: ushort\ndimension: 3\n"
                                       "sizes: 7 5 6\nencoding: raw\n\n",
                                       2);
  EXPECT_EQ(refusal(nrrd), nrrd + ": expected 420 bytes of voxels, found 418");
  const std::string missing = files.path("missing_7x5x6_uint16.raw");
  EXPECT_EQ(refusal(missing), missing + ": cannot open for reading");
  const std::string unnamed = files.write("volume.raw", VoxelType::uint16);
  EXPECT_NE(refusal(unnamed).find("expected a raw volume named NAME_XxYxZ_TYPE.raw"), std::string::npos)
      << refusal(unnamed);
  std::ofstream(files.path("v.nhdr")) << "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 7 5 6\nencoding: gzip\n";
  EXPECT_EQ(refusal(files.path("v.nhdr")), files.path("v.nhdr") + ": expected encoding: raw, got gzip");
}

TEST(BrickRead, AFileCutShortAfterItWasOpenedFailsOnlyForTheBricksPastTheCut) {
  const TempFiles files;
  const std::string path = files.write("v_7x5x6_uint16.raw", VoxelType::uint16);
  const VolumeFile file = open_volume_file(path);
  // Cut after four z slices (7·5·4 voxels): brick 0's ghosted box, [0, 4) in z, still lies before the cut; the last
  // brick's, [2, 6), does not. That the first still reads shows a brick reads only its own rows.
  fs::resize_file(path, 7 * 5 * 4 * 2);
  const BrickGrid grid(kExtent, 3);
  EXPECT_EQ(read_brick_bytes(file, grid.voxels(BrickId(0))).size(), std::size_t{5 * 5 * 5 * 2});
  try {
    (void)read_brick(file, grid.voxels(BrickId(grid.brick_count() - 1)));
    FAIL() << "a brick past the cut was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": read failed at the voxel row y=", 0), 0u) << e.what();
  }
}

TEST(BrickRead, ABoxOutsideTheVolumeIsRefused) {
  const TempFiles files;
  const VolumeFile file = open_volume_file(files.write("v_7x5x6_uint16.raw", VoxelType::uint16));
  EXPECT_THROW((void)read_brick(file, VoxelBox{{0, 0, 0}, {8, 5, 6}}), std::invalid_argument);
  EXPECT_THROW((void)read_brick_bytes(file, VoxelBox{{3, 0, 0}, {3, 5, 6}}), std::invalid_argument);
}

}  // namespace
}  // namespace brickyard::gpu
