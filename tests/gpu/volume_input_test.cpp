// Volume files whose headers or names call for more voxels than 64 bits can count: refused, naming the file, before
// any size is compared with the file's (the product used to overflow, which is undefined behaviour).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "gpu/volume.hpp"

namespace brickyard::gpu {
namespace {

std::string refusal(const std::string& path) {
  try {
    (void)read_volume(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(VolumeInput, ANrrdWhoseSizesMultiplyPastSixtyFourBitsIsRefusedNamingTheFile) {
  const std::string path = testing::TempDir() + "brickyard_huge.nrrd";
  {
    std::ofstream f(path, std::ios::binary);
    // 2^21 · 2^21 · 2^21 voxels of 2 bytes: 2^64 bytes; 4e18 · 4 · 4 overflows too.
    f << "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2097152 2097152 2097152\nencoding: raw\n\nxx";
  }
  const std::string message = refusal(path);
  EXPECT_EQ(message.rfind(path + ": a volume of 2097152x2097152x2097152 uint16 voxels is too large", 0), 0u) << message;
  {
    std::ofstream f(path, std::ios::binary);
    f << "NRRD0004\ntype: float\ndimension: 3\nsizes: 4000000000000000000 4 4\nencoding: raw\n\n";
  }
  EXPECT_NE(refusal(path).find("too large"), std::string::npos) << refusal(path);
  std::filesystem::remove(path);
}

TEST(VolumeInput, ARawFileWhoseNamedSizesOverflowIsRefusedNamingTheFile) {
  const std::string path = testing::TempDir() + "v_9223372036854775807x2x1_uint8.raw";
  { std::ofstream f(path, std::ios::binary); }
  EXPECT_NE(refusal(path).find(path + ": a volume of 9223372036854775807x2x1 uint8 voxels is too large"),
            std::string::npos)
      << refusal(path);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace brickyard::gpu
