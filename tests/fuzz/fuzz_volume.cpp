// Fuzzes the raw/NRRD volume reader (gpu/volume, its CPU part), whole and brick by brick. The first byte picks the
// form: an attached NRRD (the rest is the file), a detached NRRD header (the rest up to a line "#data" is the header,
// after it the file data.raw beside it), or a raw file whose name is the first line of the rest (its other bytes are
// the voxels).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "gpu/volume.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int form = data[0] % 3;
  const std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
  const auto bytes = [](const std::string& s) { return reinterpret_cast<const std::uint8_t*>(s.data()); };
  std::string path;
  if (form == 0) {
    path = brickyard::fuzz::write_file("fuzz.nrrd", bytes(rest), rest.size());
  } else if (form == 1) {
    const std::size_t cut = rest.find("\n#data\n");
    const std::string header = rest.substr(0, cut);
    const std::string voxels = cut == std::string::npos ? std::string() : rest.substr(cut + 7);
    (void)brickyard::fuzz::write_file("data.raw", bytes(voxels), voxels.size());
    path = brickyard::fuzz::write_file("fuzz.nhdr", bytes(header), header.size());
  } else {
    const std::size_t eol = rest.find('\n');
    std::string name = rest.substr(0, eol);
    for (char& c : name) {
      if (c == '/' || c == '\0') c = '_';  // a name, not a path
    }
    if (name.empty() || name.size() > 200 || name == "." || name == "..") return 0;
    const std::string voxels = eol == std::string::npos ? std::string() : rest.substr(eol + 1);
    path = brickyard::fuzz::write_file(name, bytes(voxels), voxels.size());
  }
  brickyard::fuzz::expect_only_input_errors([&] {
    (void)brickyard::gpu::volume_files(path);
    const brickyard::gpu::HostVolume v = brickyard::gpu::read_volume(path);
    if (static_cast<std::int64_t>(v.bytes.size()) !=
        v.extent.x * v.extent.y * v.extent.z * brickyard::gpu::voxel_bytes(v.type)) {
      std::abort();
    }
    // The brick reader agrees with the whole volume's: the whole box and its last voxel, ghosts included.
    const brickyard::gpu::VolumeFile file = brickyard::gpu::open_volume_file(path);
    const brickyard::Extent3 e = v.extent;
    for (const brickyard::VoxelBox& box : {brickyard::VoxelBox{{0, 0, 0}, {e.x, e.y, e.z}},
                                           brickyard::VoxelBox{{e.x - 1, e.y - 1, e.z - 1}, {e.x, e.y, e.z}}}) {
      if (brickyard::gpu::read_brick_bytes(file, box) != brickyard::gpu::extract_brick_bytes(v, box)) std::abort();
    }
  });
  if (form == 2) std::remove(path.c_str());  // one file per name tried would pile up
  return 0;
}
