#include "gpu/volume.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "gpu/parallel.hpp"
#include "gpu/volume_gen.hpp"

namespace brickyard::gpu {

static_assert(std::endian::native == std::endian::little, "voxel files and textures are little endian");

int voxel_bytes(VoxelType t) {
  switch (t) {
    case VoxelType::uint8:
      return 1;
    case VoxelType::uint16:
      return 2;
    case VoxelType::float32:
      return 4;
  }
  return 0;
}

std::string_view to_string(VoxelType t) {
  switch (t) {
    case VoxelType::uint8:
      return "uint8";
    case VoxelType::uint16:
      return "uint16";
    case VoxelType::float32:
      return "float32";
  }
  return "?";
}

VoxelType parse_voxel_type(std::string_view name) {
  if (name == "uint8") return VoxelType::uint8;
  if (name == "uint16") return VoxelType::uint16;
  if (name == "float32") return VoxelType::float32;
  throw std::invalid_argument("voxel type: expected uint8, uint16 or float32, got '" + std::string(name) + "'");
}

std::string_view to_string(ProceduralKind k) { return k == ProceduralKind::shells ? "shells" : "marschner-lobb"; }

ProceduralKind parse_procedural_kind(std::string_view name) {
  if (name == "shells") return ProceduralKind::shells;
  if (name == "marschner-lobb") return ProceduralKind::marschner_lobb;
  throw std::invalid_argument("procedural volume: expected shells or marschner-lobb, got '" + std::string(name) + "'");
}

std::string describe(const ProceduralSpec& spec) {
  return "synthetic:" + std::string(to_string(spec.kind)) + " seed=" + std::to_string(spec.seed);
}

float HostVolume::normalized(std::int64_t i, std::int64_t j, std::int64_t k) const {
  const auto at = static_cast<std::size_t>(index(i, j, k));
  switch (type) {
    case VoxelType::uint8:
      return static_cast<float>(bytes[at]) / 255.0f;
    case VoxelType::uint16: {
      std::uint16_t v;
      std::memcpy(&v, bytes.data() + 2 * at, 2);
      return static_cast<float>(v) / 65535.0f;
    }
    case VoxelType::float32: {
      float v;
      std::memcpy(&v, bytes.data() + 4 * at, 4);
      return v;
    }
  }
  return 0;
}

namespace {

void store_voxel(std::uint8_t* dst, VoxelType type, double v) {
  switch (type) {
    case VoxelType::uint8:
      *dst = gen::to_unorm8(v);
      break;
    case VoxelType::uint16: {
      const std::uint16_t q = gen::to_unorm16(v);
      std::memcpy(dst, &q, 2);
      break;
    }
    case VoxelType::float32: {
      const auto f = static_cast<float>(v);
      std::memcpy(dst, &f, 4);
      break;
    }
  }
}

gen::Kind gen_kind(ProceduralKind k) {
  return k == ProceduralKind::shells ? gen::Kind::shells : gen::Kind::marschner_lobb;
}

std::int64_t clamp_index(std::int64_t i, std::int64_t n) { return std::clamp<std::int64_t>(i, 0, n - 1); }

void check_box(Extent3 extent, const VoxelBox& box) {
  for (int a = 0; a < 3; ++a) {
    if (box.lo[a] < 0 || box.hi[a] > extent[a] || box.lo[a] >= box.hi[a]) {
      throw std::invalid_argument("extract_brick: box [" + std::to_string(box.lo[a]) + ", " +
                                  std::to_string(box.hi[a]) + ") on axis " + std::to_string(a) +
                                  " is empty or outside the volume's " + std::to_string(extent[a]) + " voxels");
    }
  }
}

// The ghosted brick's values, each from value(gi, gj, gk) at the clamped volume coordinates.
template <class Value>
BrickVoxels ghosted_brick(Extent3 extent, const VoxelBox& box, const Value& value) {
  check_box(extent, box);
  BrickVoxels b;
  b.box = box;
  b.nx = box.extent(0) + 2;
  b.ny = box.extent(1) + 2;
  b.nz = box.extent(2) + 2;
  b.values.resize(static_cast<std::size_t>(b.nx * b.ny * b.nz));
  std::size_t at = 0;
  for (std::int64_t k = 0; k < b.nz; ++k) {
    const std::int64_t gk = clamp_index(box.lo[2] - 1 + k, extent.z);
    for (std::int64_t j = 0; j < b.ny; ++j) {
      const std::int64_t gj = clamp_index(box.lo[1] - 1 + j, extent.y);
      for (std::int64_t i = 0; i < b.nx; ++i) b.values[at++] = value(clamp_index(box.lo[0] - 1 + i, extent.x), gj, gk);
    }
  }
  return b;
}

}  // namespace

HostVolume generate_volume(const ProceduralSpec& spec, Extent3 extent, VoxelType type) {
  if (extent.x < 1 || extent.y < 1 || extent.z < 1) {
    throw std::invalid_argument("generate_volume: extent must be >= 1 per axis, got " + std::to_string(extent.x) + "x" +
                                std::to_string(extent.y) + "x" + std::to_string(extent.z));
  }
  HostVolume vol{extent, type, {}};
  const int vb = voxel_bytes(type);
  vol.bytes.resize(static_cast<std::size_t>(extent.volume() * vb));
  const gen::Kind kind = gen_kind(spec.kind);
  // Every voxel is a function of its position alone: slices in parallel give the same bytes.
  parallel_for(extent.z, hardware_threads(), [&](std::int64_t k) {
    std::uint8_t* out = vol.bytes.data() + static_cast<std::size_t>(k * extent.x * extent.y * vb);
    for (std::int64_t j = 0; j < extent.y; ++j) {
      for (std::int64_t i = 0; i < extent.x; ++i, out += vb) {
        store_voxel(out, type, gen::voxel_value(kind, spec.seed, i, j, k, extent.x, extent.y, extent.z));
      }
    }
  });
  return vol;
}

BrickVoxels extract_brick(const HostVolume& volume, const VoxelBox& box) {
  return ghosted_brick(volume.extent, box,
                       [&](std::int64_t i, std::int64_t j, std::int64_t k) { return volume.normalized(i, j, k); });
}

BrickVoxels generate_brick(const ProceduralSpec& spec, Extent3 extent, VoxelType type, const VoxelBox& box) {
  const gen::Kind kind = gen_kind(spec.kind);
  // One voxel stored and read back as a HostVolume does, so the values are those of generate_volume's bytes.
  HostVolume one{{1, 1, 1}, type, std::vector<std::uint8_t>(static_cast<std::size_t>(voxel_bytes(type)))};
  return ghosted_brick(extent, box, [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    store_voxel(one.bytes.data(), type, gen::voxel_value(kind, spec.seed, i, j, k, extent.x, extent.y, extent.z));
    return one.normalized(0, 0, 0);
  });
}

std::vector<std::uint8_t> extract_brick_bytes(const HostVolume& volume, const VoxelBox& box) {
  check_box(volume.extent, box);
  const std::int64_t nx = box.extent(0) + 2, ny = box.extent(1) + 2, nz = box.extent(2) + 2;
  const auto vb = static_cast<std::size_t>(voxel_bytes(volume.type));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(nx * ny * nz) * vb);
  std::uint8_t* dst = out.data();
  for (std::int64_t k = 0; k < nz; ++k) {
    const std::int64_t gk = clamp_index(box.lo[2] - 1 + k, volume.extent.z);
    for (std::int64_t j = 0; j < ny; ++j) {
      const std::int64_t gj = clamp_index(box.lo[1] - 1 + j, volume.extent.y);
      for (std::int64_t i = 0; i < nx; ++i, dst += vb) {
        const std::int64_t gi = clamp_index(box.lo[0] - 1 + i, volume.extent.x);
        std::memcpy(dst, volume.bytes.data() + static_cast<std::size_t>(volume.index(gi, gj, gk)) * vb, vb);
      }
    }
  }
  return out;
}

std::string raw_file_name(const RawName& n) {
  return n.name + "_" + std::to_string(n.extent.x) + "x" + std::to_string(n.extent.y) + "x" +
         std::to_string(n.extent.z) + "_" + std::string(to_string(n.type)) + ".raw";
}

RawName parse_raw_file_name(std::string_view path) {
  const std::string file = std::filesystem::path(path).filename().string();
  const auto fail = [&] {
    return std::invalid_argument(std::string(path) +
                                 ": expected a raw volume named NAME_XxYxZ_TYPE.raw (TYPE uint8, uint16 or float32)");
  };
  if (file.size() < 4 || file.substr(file.size() - 4) != ".raw") throw fail();
  const std::string stem = file.substr(0, file.size() - 4);
  const auto type_sep = stem.rfind('_');
  if (type_sep == std::string::npos || type_sep == 0) throw fail();
  const auto dims_sep = stem.rfind('_', type_sep - 1);
  if (dims_sep == std::string::npos || dims_sep == 0) throw fail();
  RawName n;
  n.name = stem.substr(0, dims_sep);
  try {
    n.type = parse_voxel_type(stem.substr(type_sep + 1));
  } catch (const std::invalid_argument&) {
    throw fail();
  }
  const std::string dims = stem.substr(dims_sep + 1, type_sep - dims_sep - 1);
  std::int64_t v[3];
  const char* p = dims.data();
  const char* end = dims.data() + dims.size();
  for (int a = 0; a < 3; ++a) {
    const auto r = std::from_chars(p, end, v[a]);
    if (r.ec != std::errc() || v[a] < 1) throw fail();
    p = r.ptr;
    if (a < 2) {
      if (p == end || *p != 'x') throw fail();
      ++p;
    }
  }
  if (p != end) throw fail();
  n.extent = {v[0], v[1], v[2]};
  return n;
}

namespace {

void refuse_directory(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::invalid_argument(path + ": is a directory, not a volume file");
}

// The bytes of voxels a file's extent and type call for. Refuses (naming the file) a product past 2^62 bytes,
// which would overflow before any file size could be compared with it.
std::int64_t voxel_byte_count(const std::string& path, Extent3 extent, VoxelType type) {
  std::int64_t n = voxel_bytes(type);
  for (const std::int64_t edge : {extent.x, extent.y, extent.z}) {
    if (__builtin_mul_overflow(n, edge, &n) || n > (std::int64_t{1} << 62)) {
      throw std::invalid_argument(path + ": a volume of " + std::to_string(extent.x) + "x" + std::to_string(extent.y) +
                                  "x" + std::to_string(extent.z) + " " + std::string(to_string(type)) +
                                  " voxels is too large (more than 2^62 bytes)");
    }
  }
  return n;
}

// Unbuffered, each read is one read of the file of exactly its bytes (a brick's rows, not the buffer's worth after
// every seek).
std::ifstream open_for_reading(const std::string& path, bool buffered = true) {
  refuse_directory(path);
  std::ifstream in;
  if (!buffered) in.rdbuf()->pubsetbuf(nullptr, 0);
  in.open(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open for reading");
  return in;
}

// Refuses a data file whose bytes from `offset` on are not `count`, naming it.
void check_data_size(const std::string& path, std::int64_t offset, std::int64_t count) {
  std::ifstream in = open_for_reading(path);
  in.seekg(0, std::ios::end);
  const std::int64_t size = in.tellg();
  if (size - offset != count) {
    throw std::invalid_argument(path + ": expected " + std::to_string(count) + " bytes of voxels, found " +
                                std::to_string(size - offset));
  }
}

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

VoxelType nrrd_type(const std::string& path, const std::string& t) {
  if (t == "uchar" || t == "unsigned char" || t == "uint8" || t == "uint8_t") return VoxelType::uint8;
  if (t == "ushort" || t == "unsigned short" || t == "uint16" || t == "uint16_t" || t == "unsigned short int") {
    return VoxelType::uint16;
  }
  if (t == "float") return VoxelType::float32;
  throw std::invalid_argument(path + ": NRRD type '" + t + "' is not supported (expected uchar, ushort or float)");
}

// A NRRD header: the volume's extent and type, and where its voxels are (its data file's size unchecked).
VolumeFile read_nrrd_header(const std::string& path) {
  std::ifstream in = open_for_reading(path);
  std::string line;
  if (!std::getline(in, line) || line.rfind("NRRD", 0) != 0) {
    throw std::invalid_argument(path + ": expected a NRRD header starting with 'NRRD000X'");
  }
  VolumeFile vol;
  vol.path = path;
  vol.data_path = path;  // attached: from data_offset of the header file on
  bool detached = false;
  bool have_type = false, have_sizes = false;
  bool big_endian = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;  // attached data follows the blank line
    if (line[0] == '#') continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;  // key:=value pairs and the like are ignored
    const std::string key = trim(line.substr(0, colon));
    std::string value = trim(line.substr(colon + 1));
    if (!value.empty() && value[0] == '=') continue;
    if (key == "type") {
      vol.type = nrrd_type(path, value);
      have_type = true;
    } else if (key == "dimension" && value != "3") {
      throw std::invalid_argument(path + ": expected dimension: 3, got " + value);
    } else if (key == "sizes") {
      std::istringstream s(value);
      if (!(s >> vol.extent.x >> vol.extent.y >> vol.extent.z) || vol.extent.x < 1 || vol.extent.y < 1 ||
          vol.extent.z < 1) {
        throw std::invalid_argument(path + ": expected three positive sizes, got '" + value + "'");
      }
      have_sizes = true;
    } else if (key == "encoding" && value != "raw") {
      throw std::invalid_argument(path + ": expected encoding: raw, got " + value);
    } else if (key == "endian") {
      big_endian = value == "big";
    } else if (key == "data file" || key == "datafile") {
      vol.data_path = (std::filesystem::path(path).parent_path() / value).string();
      detached = true;
    }
  }
  if (!have_type || !have_sizes) throw std::invalid_argument(path + ": NRRD header lacks 'type' or 'sizes'");
  if (big_endian && vol.type != VoxelType::uint8) {
    throw std::invalid_argument(path + ": big-endian NRRD data is not supported");
  }
  in.clear();  // a header that ends without its blank line: attached data would start at the end of the file
  vol.data_offset = detached ? 0 : static_cast<std::int64_t>(in.tellg());
  return vol;
}

bool is_nrrd(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".nhdr" || ext == ".nrrd";
}

}  // namespace

VolumeFile open_volume_file(const std::string& path) {
  VolumeFile f;
  if (is_nrrd(path)) {
    f = read_nrrd_header(path);
  } else {
    const RawName n = parse_raw_file_name(path);
    f = VolumeFile{path, path, 0, n.extent, n.type};
  }
  check_data_size(f.data_path, f.data_offset, voxel_byte_count(path, f.extent, f.type));
  return f;
}

HostVolume read_volume(const std::string& path) {
  const VolumeFile f = open_volume_file(path);
  HostVolume vol{f.extent, f.type, {}};
  vol.bytes.resize(static_cast<std::size_t>(f.extent.volume() * voxel_bytes(f.type)));
  std::ifstream in = open_for_reading(f.data_path);
  in.seekg(f.data_offset);
  in.read(reinterpret_cast<char*>(vol.bytes.data()), static_cast<std::streamsize>(vol.bytes.size()));
  if (!in) throw std::invalid_argument(f.data_path + ": read failed");
  return vol;
}

namespace {

// The ghosted box [lo − 1, hi + 1) of `box` clamped to the file's extent, read as a volume of its own, row by row
// along x; `local` is `box` in its coordinates. The clamped border of the sub-volume is the volume's own wherever a
// ghost voxel falls outside the volume, so its bricks are the volume's.
struct SubVolume {
  HostVolume volume;
  VoxelBox local;
};

SubVolume read_sub_volume(const VolumeFile& file, const VoxelBox& box) {
  check_box(file.extent, box);
  SubVolume sub;
  std::array<std::int64_t, 3> origin{}, size{};
  for (int a = 0; a < 3; ++a) {
    origin[a] = std::max<std::int64_t>(box.lo[a] - 1, 0);
    size[a] = std::min(box.hi[a] + 1, file.extent[a]) - origin[a];
    sub.local.lo[a] = box.lo[a] - origin[a];
    sub.local.hi[a] = box.hi[a] - origin[a];
  }
  sub.volume = HostVolume{{size[0], size[1], size[2]}, file.type, {}};
  const std::int64_t vb = voxel_bytes(file.type);
  const std::int64_t row_bytes = size[0] * vb;
  sub.volume.bytes.resize(static_cast<std::size_t>(row_bytes * size[1] * size[2]));
  std::ifstream in = open_for_reading(file.data_path, false);
  char* row = reinterpret_cast<char*>(sub.volume.bytes.data());
  for (std::int64_t k = origin[2]; k < origin[2] + size[2]; ++k) {
    for (std::int64_t j = origin[1]; j < origin[1] + size[1]; ++j, row += row_bytes) {
      in.seekg(file.data_offset + ((k * file.extent.y + j) * file.extent.x + origin[0]) * vb);
      in.read(row, row_bytes);
      if (!in) {
        throw std::invalid_argument(file.data_path + ": read failed at the voxel row y=" + std::to_string(j) +
                                    " z=" + std::to_string(k) + " (shorter than when it was opened?)");
      }
    }
  }
  return sub;
}

}  // namespace

BrickVoxels read_brick(const VolumeFile& file, const VoxelBox& box) {
  const SubVolume sub = read_sub_volume(file, box);
  BrickVoxels b = extract_brick(sub.volume, sub.local);
  b.box = box;
  return b;
}

std::vector<std::uint8_t> read_brick_bytes(const VolumeFile& file, const VoxelBox& box) {
  const SubVolume sub = read_sub_volume(file, box);
  return extract_brick_bytes(sub.volume, sub.local);
}

std::vector<std::string> volume_files(const std::string& path) {
  if (!is_nrrd(path)) return {path};
  const VolumeFile h = read_nrrd_header(path);
  if (h.data_path == path) return {path};
  return {path, h.data_path};
}

std::string write_volume(const std::string& dir, const std::string& name, const HostVolume& volume) {
  const RawName n{name, volume.extent, volume.type};
  const std::string raw = raw_file_name(n);
  const auto raw_path = std::filesystem::path(dir) / raw;
  {
    std::ofstream out(raw_path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(volume.bytes.data()), static_cast<std::streamsize>(volume.bytes.size()));
    if (!out) throw std::invalid_argument(raw_path.string() + ": write failed");
  }
  const std::string nrrd_type_name = volume.type == VoxelType::uint8    ? "uchar"
                                     : volume.type == VoxelType::uint16 ? "ushort"
                                                                        : "float";
  auto nhdr_path = raw_path;
  nhdr_path.replace_extension(".nhdr");
  std::ofstream hdr(nhdr_path);
  hdr << "NRRD0004\n# written by brickyard\ntype: " << nrrd_type_name << "\ndimension: 3\nsizes: " << volume.extent.x
      << ' ' << volume.extent.y << ' ' << volume.extent.z << "\nencoding: raw\nendian: little\ndata file: " << raw
      << "\n";
  if (!hdr) throw std::invalid_argument(nhdr_path.string() + ": write failed");
  return raw_path.string();
}

}  // namespace brickyard::gpu
