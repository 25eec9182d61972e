#pragma once
// Volumes on the host: voxel types, procedural generators (CPU versions of the GPU generator), bricks with ghost
// voxels for the CPU reference raycaster, and files — raw volumes named like the Open SciVis datasets
// (`name_XxYxZ_uint16.raw`) and NRRD headers (raw encoding, detached .nhdr or attached .nrrd).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/brick_grid.hpp"

namespace brickyard::gpu {

enum class VoxelType : std::uint8_t { uint8, uint16, float32 };
int voxel_bytes(VoxelType t);
std::string_view to_string(VoxelType t);  // "uint8", "uint16", "float32"
// Throws std::invalid_argument listing the names.
VoxelType parse_voxel_type(std::string_view name);

enum class ProceduralKind : std::uint8_t { shells, marschner_lobb };
std::string_view to_string(ProceduralKind k);  // "shells", "marschner-lobb"
ProceduralKind parse_procedural_kind(std::string_view name);

struct ProceduralSpec {
  ProceduralKind kind{ProceduralKind::shells};
  std::uint64_t seed{1};
};
// "synthetic:shells seed=1", the provenance string written into traces.
std::string describe(const ProceduralSpec& spec);

// A whole volume, x fastest, little-endian voxels of `type`.
struct HostVolume {
  Extent3 extent{};
  VoxelType type{VoxelType::uint16};
  std::vector<std::uint8_t> bytes;

  [[nodiscard]] std::int64_t index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return i + extent.x * (j + extent.y * k);
  }
  // The value as the texture unit reads it: unsigned integers normalised to [0, 1] (v / 255, v / 65535), floats
  // as they are.
  [[nodiscard]] float normalized(std::int64_t i, std::int64_t j, std::int64_t k) const;
};

// The CPU version of the GPU generator: bit-identical voxels (see gpu/volume_gen.hpp).
HostVolume generate_volume(const ProceduralSpec& spec, Extent3 extent, VoxelType type);

// A brick's voxels as the CPU reference samples them: the box [lo − 1, hi + 1) per axis (one ghost voxel per side),
// coordinates outside the volume clamped to its border (the whole-volume texture's clamp addressing), normalised.
struct BrickVoxels {
  VoxelBox box;                      // the brick's own voxels, without ghosts
  std::int64_t nx{0}, ny{0}, nz{0};  // box extent + 2
  std::vector<float> values;
  [[nodiscard]] float at(int i, int j, int k) const {
    return values[static_cast<std::size_t>(i + nx * (j + ny * static_cast<std::int64_t>(k)))];
  }
};
BrickVoxels extract_brick(const HostVolume& volume, const VoxelBox& box);
// The same brick of a procedural volume of `extent`, generated alone: value for value what
// extract_brick(generate_volume(spec, extent, type), box) gives, without the whole volume (a renderer that holds
// only some bricks). Throws std::invalid_argument for a box outside the extent.
BrickVoxels generate_brick(const ProceduralSpec& spec, Extent3 extent, VoxelType type, const VoxelBox& box);
// The same ghosted box in the volume's own voxel type, x fastest (what the GPU uploads into a brick's texture).
std::vector<std::uint8_t> extract_brick_bytes(const HostVolume& volume, const VoxelBox& box);

// Files. A raw file's name carries its size and type: `name_XxYxZ_TYPE.raw` with TYPE uint8, uint16 or float32.
struct RawName {
  std::string name;
  Extent3 extent{};
  VoxelType type{VoxelType::uint16};
};
std::string raw_file_name(const RawName& n);
// Parses the file name (any directory is ignored); throws std::invalid_argument naming the file and the expected form.
RawName parse_raw_file_name(std::string_view path);

// Reads `*.raw` (size and type from the name), `*.nhdr` (detached header) or `*.nrrd` (attached header); NRRD must
// be 3D, `encoding: raw`, little endian for multi-byte types. Throws std::invalid_argument naming the file and the
// problem (size mismatch, unsupported field, unreadable file).
HostVolume read_volume(const std::string& path);
// A volume file opened without reading a voxel: its extent and type (from the raw file's name or the NRRD header)
// and where its voxels lie, the data file's size checked against them.
struct VolumeFile {
  std::string path;       // as given: the raw file or the NRRD header
  std::string data_path;  // the file that holds the voxels: `path`, or a detached header's data file
  std::int64_t data_offset{0};
  Extent3 extent{};
  VoxelType type{VoxelType::uint16};
};
// Parses the name or header as read_volume does and throws as it does (unknown name or format, unreadable file, a
// data file shorter or longer than its voxels).
VolumeFile open_volume_file(const std::string& path);
// One brick of the file with its ghost voxels, read alone: value for value what extract_brick(read_volume(path), box)
// gives, reading only the box [lo − 1, hi + 1) clamped to the volume (one seek and read per row of voxels along x).
// Throws std::invalid_argument for a box outside the extent and, naming the file, for a file that cannot be read
// (or has become shorter since it was opened).
BrickVoxels read_brick(const VolumeFile& file, const VoxelBox& box);
// The same in the file's own voxel type, x fastest: what extract_brick_bytes(read_volume(path), box) gives.
std::vector<std::uint8_t> read_brick_bytes(const VolumeFile& file, const VoxelBox& box);
// The files read_volume reads for `path`: the file itself and, for a detached NRRD header, its data file. Throws as
// read_volume for a header it cannot read.
std::vector<std::string> volume_files(const std::string& path);
// Writes `dir/name_XxYxZ_TYPE.raw` and, beside it, `dir/name_XxYxZ_TYPE.nhdr` pointing at it; returns the raw path.
std::string write_volume(const std::string& dir, const std::string& name, const HostVolume& volume);

}  // namespace brickyard::gpu
