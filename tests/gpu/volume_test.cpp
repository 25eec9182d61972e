#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "gpu/volume.hpp"
#include "gpu/volume_gen.hpp"
#include "tests/support/temp_path.hpp"

namespace brickyard::gpu {
namespace {

std::filesystem::path temp_dir(const char* name) {
  const auto d = test::unique_temp_path(name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(DeterministicTrig, MatchesTheStandardLibraryWithinRounding) {
  for (double x = -60.0; x <= 60.0; x += 0.0137) {
    ASSERT_NEAR(gen::det_sin(x), std::sin(x), 2e-15) << x;
    ASSERT_NEAR(gen::det_cos(x), std::cos(x), 2e-15) << x;
  }
}

TEST(MarschnerLobb, HasTheTextbookValuesAtTheCentreAndOnTheAxis) {
  // ρ(0,0,0) = (1 − sin 0 + α(1 + cos(2π·6)))/(2(1 + α)) = 1.5/2.5.
  EXPECT_NEAR(gen::marschner_lobb(0, 0, 0), 0.6, 1e-15);
  // z = 1: sin(π/2) = 1, so ρ = α(1 + ρ_r)/(2(1 + α)) = 0.2 at r = 0.
  EXPECT_NEAR(gen::marschner_lobb(0, 0, 1), 0.2, 1e-15);
}

TEST(ProceduralVolume, IsDeterministicInTheSeedAndHasEmptySpaceAroundABody) {
  const Extent3 e{24, 20, 28};
  const HostVolume a = generate_volume({ProceduralKind::shells, 4}, e, VoxelType::uint16);
  const HostVolume b = generate_volume({ProceduralKind::shells, 4}, e, VoxelType::uint16);
  const HostVolume c = generate_volume({ProceduralKind::shells, 5}, e, VoxelType::uint16);
  EXPECT_EQ(a.bytes, b.bytes);
  EXPECT_NE(a.bytes, c.bytes);
  ASSERT_EQ(a.bytes.size(), static_cast<std::size_t>(e.volume() * 2));
  EXPECT_EQ(a.normalized(0, 0, 0), 0.0f);     // a corner: empty space
  EXPECT_GT(a.normalized(12, 10, 14), 0.2f);  // the centre: the body's core
  // The same values in every type, up to quantisation.
  const HostVolume f = generate_volume({ProceduralKind::shells, 4}, e, VoxelType::float32);
  const HostVolume u8 = generate_volume({ProceduralKind::shells, 4}, e, VoxelType::uint8);
  for (std::int64_t k = 0; k < e.z; k += 3) {
    for (std::int64_t i = 0; i < e.x; i += 3) {
      EXPECT_NEAR(a.normalized(i, 7, k), f.normalized(i, 7, k), 0.6 / 65535);
      EXPECT_NEAR(u8.normalized(i, 7, k), f.normalized(i, 7, k), 0.6 / 255);
    }
  }
}

TEST(ExtractBrick, AddsOneGhostVoxelPerSideClampedAtTheVolumeBorder) {
  const HostVolume v = generate_volume({ProceduralKind::marschner_lobb, 1}, {10, 9, 8}, VoxelType::float32);
  const BrickVoxels b = extract_brick(v, {{0, 3, 4}, {5, 9, 8}});
  EXPECT_EQ(b.nx, 7);
  EXPECT_EQ(b.ny, 8);
  EXPECT_EQ(b.nz, 6);
  EXPECT_EQ(b.at(1, 1, 1), v.normalized(0, 3, 4));
  EXPECT_EQ(b.at(0, 0, 0), v.normalized(0, 2, 3));  // x clamped at 0, y and z real neighbours
  EXPECT_EQ(b.at(6, 7, 5), v.normalized(5, 8, 7));  // y and z clamped at the far border
  const std::vector<std::uint8_t> bytes = extract_brick_bytes(v, {{0, 3, 4}, {5, 9, 8}});
  float x;
  std::memcpy(&x, bytes.data() + 4 * (1 + 7 * (1 + 8 * 1)), 4);
  EXPECT_EQ(x, v.normalized(0, 3, 4));
  EXPECT_THROW(extract_brick(v, {{0, 0, 0}, {11, 1, 1}}), std::invalid_argument);
}

TEST(RawFileName, RoundTripsTheOpenSciVisConvention) {
  const RawName n = parse_raw_file_name("/data/skull_256x256x256_uint8.raw");
  EXPECT_EQ(n.name, "skull");
  EXPECT_EQ(n.extent, (Extent3{256, 256, 256}));
  EXPECT_EQ(n.type, VoxelType::uint8);
  const RawName m = parse_raw_file_name("chameleon_1024x1024x1080_uint16.raw");
  EXPECT_EQ(m.extent, (Extent3{1024, 1024, 1080}));
  EXPECT_EQ(raw_file_name(m), "chameleon_1024x1024x1080_uint16.raw");
  EXPECT_EQ(parse_raw_file_name("my_vol_2x3x4_float32.raw").name, "my_vol");
  for (const char* bad : {"skull.raw", "skull_256x256_uint8.raw", "skull_256x256x256_int8.raw",
                          "skull_256x256x256_uint8.dat", "skull_0x1x1_uint8.raw", "s_1x2x3x_uint8.raw"}) {
    EXPECT_THROW(parse_raw_file_name(bad), std::invalid_argument) << bad;
  }
}

TEST(VolumeFiles, RawAndNrrdRoundTrip) {
  const auto dir = temp_dir("brickyard_volume_test");
  const HostVolume v = generate_volume({ProceduralKind::shells, 2}, {6, 5, 4}, VoxelType::uint16);
  const std::string raw = write_volume(dir.string(), "shells", v);
  EXPECT_EQ(std::filesystem::path(raw).filename(), "shells_6x5x4_uint16.raw");
  for (const std::string& p : {raw, (dir / "shells_6x5x4_uint16.nhdr").string()}) {
    const HostVolume r = read_volume(p);
    EXPECT_EQ(r.extent, v.extent) << p;
    EXPECT_EQ(r.type, v.type) << p;
    EXPECT_EQ(r.bytes, v.bytes) << p;
  }
  // An attached header: the data follow the blank line.
  const auto attached = dir / "a.nrrd";
  {
    std::ofstream f(attached, std::ios::binary);
    f << "NRRD0004\ntype: unsigned short\ndimension: 3\nsizes: 6 5 4\nencoding: raw\nendian: little\n\n";
    f.write(reinterpret_cast<const char*>(v.bytes.data()), static_cast<std::streamsize>(v.bytes.size()));
  }
  EXPECT_EQ(read_volume(attached.string()).bytes, v.bytes);
  // A raw file one voxel short, a gzip NRRD and a 2D NRRD are refused, naming the file.
  std::filesystem::resize_file(raw, v.bytes.size() - 2);
  EXPECT_THROW(read_volume(raw), std::invalid_argument);
  {
    std::ofstream f(dir / "z.nhdr");
    f << "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\ndata file: x.raw\n";
  }
  EXPECT_THROW(read_volume((dir / "z.nhdr").string()), std::invalid_argument);
  {
    std::ofstream f(dir / "d.nhdr");
    f << "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 2 2\nencoding: raw\ndata file: x.raw\n";
  }
  try {
    read_volume((dir / "d.nhdr").string());
    FAIL() << "a 2D NRRD must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("d.nhdr"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(VolumeFiles, ADirectoryNamedLikeAVolumeIsRefusedAsOne) {
  const auto d = temp_dir("brickyard_volume_dirs");
  for (const char* name : {"d_8x8x8_uint8.raw", "d.nhdr"}) {
    std::filesystem::create_directory(d / name);
    try {
      (void)read_volume((d / name).string());
      ADD_FAILURE() << name << " was read";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("is a directory, not a volume file"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(d);
}

}  // namespace
}  // namespace brickyard::gpu
