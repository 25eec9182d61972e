#include "core/trace.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <tuple>

#include "core/cost_model.hpp"
#include "core/number_text.hpp"

namespace brickyard {

static_assert(std::endian::native == std::endian::little, "the trace format is little endian");

namespace {

constexpr char kMagic[8] = {'B', 'R', 'I', 'C', 'K', 'Y', 'T', 'R'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kFixedBytes = 40;
constexpr std::size_t kBoxBytes = 16;
constexpr std::size_t kPoseBytes = 48;
constexpr int kMaxLevel = 16;                // indices are stored as u16
constexpr std::size_t kLog8RangeBytes = 16;  // f64 lo_ms, f64 step before log8 codes
constexpr int kLog8Top = 255;                // the largest code: hi

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[n] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();

std::size_t pad8(std::size_t n) { return (n + 7) / 8 * 8; }

auto box_key(const JobBox& b) {
  return std::make_tuple(b.depth(), b.level[0], b.level[1], b.level[2], b.index[0], b.index[1], b.index[2]);
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string unescape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size()) {
      out += s[i + 1] == 'n' ? '\n' : s[i + 1];
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string header_text(const TraceHeader& h) {
  std::string t;
  const auto put = [&t](const char* key, const std::string& value) {
    t += std::string(key) + "=" + escape(value) + "\n";
  };
  put("gpu", h.gpu);
  put("driver", h.driver);
  put("cuda", h.cuda);
  put("date", h.date);
  put("command", h.command);
  put("volume_source", h.volume_source);
  put("transfer_function", h.transfer_function);
  put("renderer", h.renderer);
  if (!h.encoded_from.empty()) put("encoded_from", h.encoded_from);
  put("volume", std::to_string(h.volume.x) + "," + std::to_string(h.volume.y) + "," + std::to_string(h.volume.z));
  put("voxel_bytes", std::to_string(h.voxel_bytes));
  put("brick_size", std::to_string(h.brick_size));
  put("image", std::to_string(h.image_width) + "," + std::to_string(h.image_height));
  put("fov_y_deg", num(h.fov_y_deg));
  put("step", num(h.step));
  put("camera.frames", std::to_string(h.camera.frames));
  put("camera.seed", std::to_string(h.camera.seed));
  put("camera.candidates", std::to_string(h.camera.candidates));
  put("camera.max_distance", num(h.camera.max_distance));
  put("camera.max_step", num(h.camera.max_step));
  put("max_depth", std::to_string(h.max_depth));
  put("limits.max_depth", std::to_string(h.limits.max_depth));
  put("limits.min_edge", std::to_string(h.limits.min_edge));
  return t;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw TraceError(path + ": " + what); }

// Parses "a,b,c" into n integers.
template <std::size_t N>
std::array<std::int64_t, N> parse_ints(const std::string& path, const std::string& key, const std::string& v) {
  std::array<std::int64_t, N> out{};
  std::size_t pos = 0;
  for (std::size_t i = 0; i < N; ++i) {
    std::size_t used = 0;
    try {
      out[i] = std::stoll(v.substr(pos), &used);
    } catch (const std::exception&) {
      fail(path, "header key '" + key + "': expected " + std::to_string(N) + " integers, got '" + v + "'");
    }
    pos += used;
    if (i + 1 < N) {
      if (pos >= v.size() || v[pos] != ',') {
        fail(path, "header key '" + key + "': expected " + std::to_string(N) + " integers, got '" + v + "'");
      }
      ++pos;
    }
  }
  if (pos != v.size()) fail(path, "header key '" + key + "': trailing characters in '" + v + "'");
  return out;
}

double parse_double(const std::string& path, const std::string& key, const std::string& v) {
  std::size_t used = 0;
  double d = 0;
  try {
    d = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty()) fail(path, "header key '" + key + "': expected a number, got '" + v + "'");
  return d;
}

TraceHeader parse_header(const std::string& path, const std::string& text) {
  std::map<std::string, std::string> kv;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    if (line.empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) fail(path, "header line without '=': '" + line + "'");
    kv[line.substr(0, eq)] = unescape(line.substr(eq + 1));
  }
  const auto get = [&](const char* key) -> const std::string& {
    const auto it = kv.find(key);
    if (it == kv.end()) fail(path, std::string("header lacks key '") + key + "'");
    return it->second;
  };
  const auto get_int = [&](const char* key) { return parse_ints<1>(path, key, get(key))[0]; };
  TraceHeader h;
  h.gpu = get("gpu");
  h.driver = get("driver");
  h.cuda = get("cuda");
  h.date = get("date");
  h.command = get("command");
  h.volume_source = get("volume_source");
  h.transfer_function = get("transfer_function");
  if (kv.contains("renderer")) h.renderer = kv["renderer"];
  if (kv.contains("encoded_from")) h.encoded_from = kv["encoded_from"];
  const auto vol = parse_ints<3>(path, "volume", get("volume"));
  h.volume = {vol[0], vol[1], vol[2]};
  h.voxel_bytes = static_cast<int>(get_int("voxel_bytes"));
  h.brick_size = get_int("brick_size");
  const auto img = parse_ints<2>(path, "image", get("image"));
  h.image_width = static_cast<int>(img[0]);
  h.image_height = static_cast<int>(img[1]);
  h.fov_y_deg = parse_double(path, "fov_y_deg", get("fov_y_deg"));
  h.step = parse_double(path, "step", get("step"));
  h.camera.volume = h.volume;
  h.camera.frames = static_cast<int>(get_int("camera.frames"));
  h.camera.seed = static_cast<std::uint64_t>(get_int("camera.seed"));
  h.camera.candidates = static_cast<int>(get_int("camera.candidates"));
  h.camera.max_distance = parse_double(path, "camera.max_distance", get("camera.max_distance"));
  h.camera.max_step = parse_double(path, "camera.max_step", get("camera.max_step"));
  h.max_depth = static_cast<int>(get_int("max_depth"));
  h.limits.max_depth = static_cast<int>(get_int("limits.max_depth"));
  h.limits.min_edge = get_int("limits.min_edge");
  return h;
}

// The header's values, each in the range the rest of brickyard accepts, so that a trace that passes here never
// fails later with a message that does not name it.
void check_header(const std::string& where, const TraceHeader& h) {
  const auto bad = [&](const char* key, const std::string& expected, const std::string& got) {
    fail(where, std::string("header ") + key + ": expected " + expected + ", got " + got);
  };
  if (h.volume.x < 1 || h.volume.y < 1 || h.volume.z < 1) {
    bad("volume", "sizes >= 1",
        std::to_string(h.volume.x) + "," + std::to_string(h.volume.y) + "," + std::to_string(h.volume.z));
  }
  if (h.brick_size < 1) bad("brick_size", ">= 1", std::to_string(h.brick_size));
  if (h.voxel_bytes != 1 && h.voxel_bytes != 2 && h.voxel_bytes != 4) {
    bad("voxel_bytes", "1, 2 or 4", std::to_string(h.voxel_bytes));
  }
  if (h.image_width < 1 || h.image_height < 1 || h.image_width > 32768 || h.image_height > 32768) {
    bad("image", "W,H in [1, 32768]", std::to_string(h.image_width) + "," + std::to_string(h.image_height));
  }
  if (!(h.fov_y_deg > 0 && h.fov_y_deg < 180)) bad("fov_y_deg", "degrees in (0, 180)", number_text(h.fov_y_deg));
  if (!(h.step >= kMinRayStep && h.step <= kMaxRayStep)) {
    bad("step", "voxels in " + ray_step_range(), number_text(h.step));
  }
  if (h.camera.frames < 0) bad("camera.frames", ">= 0", std::to_string(h.camera.frames));
  if (h.camera.candidates < 1) bad("camera.candidates", ">= 1", std::to_string(h.camera.candidates));
  if (!(h.camera.max_distance > 0.5) || !std::isfinite(h.camera.max_distance)) {
    bad("camera.max_distance", "a finite number > 0.5", number_text(h.camera.max_distance));
  }
  if (!(h.camera.max_step > 0) || !std::isfinite(h.camera.max_step)) {
    bad("camera.max_step", "a finite number > 0", number_text(h.camera.max_step));
  }
  // Levels summed over the axes, as policy.max_depth (each box's per-axis levels are checked against kMaxLevel).
  if (h.max_depth < 0 || h.max_depth > 32) bad("max_depth", "0..32", std::to_string(h.max_depth));
  if (h.limits.max_depth < 0 || h.limits.max_depth > 32) {
    bad("limits.max_depth", "0..32", std::to_string(h.limits.max_depth));
  }
  if (h.limits.min_edge < 1) bad("limits.min_edge", ">= 1", std::to_string(h.limits.min_edge));
}

void check_frames(const std::string& where, const TraceHeader& h, std::int32_t frames) {
  if (h.camera.frames != frames) {
    fail(where, "header camera.frames is " + std::to_string(h.camera.frames) + " but the trace holds " +
                    std::to_string(frames) + " frames");
  }
}

// The structural checks shared by the writer and the reader; `where` prefixes the messages.
void check_structure(const std::string& where, const Trace& t) {
  check_header(where, t.header);
  check_frames(where, t.header, t.frames);
  const BrickGrid grid(t.header.volume, t.header.brick_size);
  const auto bricks = static_cast<std::size_t>(grid.brick_count());
  if (t.brick_offset.size() != bricks + 1) {
    fail(where, "expected " + std::to_string(bricks + 1) + " brick offsets for " + std::to_string(bricks) +
                    " bricks, got " + std::to_string(t.brick_offset.size()));
  }
  if (t.brick_offset.front() != 0 || static_cast<std::size_t>(t.brick_offset.back()) != t.boxes.size()) {
    fail(where, "brick offsets must run from 0 to the box count " + std::to_string(t.boxes.size()));
  }
  for (std::size_t b = 0; b < bricks; ++b) {
    const std::int32_t lo = t.brick_offset[b], hi = t.brick_offset[b + 1];
    if (hi <= lo) fail(where, "brick " + std::to_string(b) + " has no boxes (every brick needs its whole-brick box)");
    if (t.boxes[static_cast<std::size_t>(lo)].depth() != 0) {
      fail(where, "brick " + std::to_string(b) + "'s first box is not the whole brick");
    }
    for (std::int32_t i = lo; i < hi; ++i) {
      const JobBox& box = t.boxes[static_cast<std::size_t>(i)];
      if (box.brick.index() != b) {
        fail(where, "box " + std::to_string(i) + " belongs to brick " + std::to_string(box.brick.value()) +
                        " but lies in brick " + std::to_string(b) + "'s range");
      }
      for (int a = 0; a < 3; ++a) {
        if (box.level[a] > kMaxLevel || box.index[a] >= (1u << box.level[a])) {
          fail(where, "box " + std::to_string(i) + " has level " + std::to_string(box.level[a]) + " and index " +
                          std::to_string(box.index[a]) + " on axis " + std::to_string(a));
        }
      }
      if (i > lo && !trace_box_less(t.boxes[static_cast<std::size_t>(i - 1)], box)) {
        fail(where, "boxes of brick " + std::to_string(b) + " are not in trace order (depth, levels, indices)");
      }
    }
  }
  if (t.frames < 0) fail(where, "negative frame count");
  if (t.cost_ms.size() != static_cast<std::size_t>(t.frames) * t.boxes.size()) {
    fail(where, "expected " + std::to_string(static_cast<std::size_t>(t.frames) * t.boxes.size()) +
                    " costs (frames x boxes), got " + std::to_string(t.cost_ms.size()));
  }
  if (!t.poses.empty() && t.poses.size() != static_cast<std::size_t>(t.frames)) {
    fail(where, "expected no poses or one per frame (" + std::to_string(t.frames) + "), got " +
                    std::to_string(t.poses.size()));
  }
  for (std::size_t i = 0; i < t.poses.size(); ++i) {
    const CameraPose& p = t.poses[i];
    const bool finite = std::isfinite(p.eye.x) && std::isfinite(p.eye.y) && std::isfinite(p.eye.z) &&
                        std::isfinite(p.focus.x) && std::isfinite(p.focus.y) && std::isfinite(p.focus.z);
    if (!finite || (p.eye.x == p.focus.x && p.eye.y == p.focus.y && p.eye.z == p.focus.z)) {
      fail(where, "pose of frame " + std::to_string(i) + " is not a camera (non-finite, or eye equal to focus)");
    }
  }
  for (std::size_t i = 0; i < t.cost_ms.size(); ++i) {
    if (!(t.cost_ms[i] >= 0.0f) || !std::isfinite(t.cost_ms[i])) {
      fail(where, "cost of frame " + std::to_string(i / std::max<std::size_t>(t.boxes.size(), 1)) + ", box " +
                      std::to_string(i % std::max<std::size_t>(t.boxes.size(), 1)) + " must be finite and >= 0, got " +
                      std::to_string(t.cost_ms[i]));
    }
  }
}

template <class T>
void append(std::vector<std::uint8_t>& out, const T& v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

template <class T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace

bool trace_box_less(const JobBox& a, const JobBox& b) { return box_key(a) < box_key(b); }

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  crc = ~crc;
  for (const std::uint8_t b : bytes) crc = kCrcTable[(crc ^ b) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

std::uint16_t float_to_half(float f) {
  const auto x = std::bit_cast<std::uint32_t>(f);
  const std::uint32_t sign = (x >> 16) & 0x8000u;
  const std::uint32_t abs = x & 0x7FFFFFFFu;
  if (abs >= 0x7F800000u) return static_cast<std::uint16_t>(sign | 0x7C00u | (abs > 0x7F800000u ? 0x200u : 0u));
  if (abs >= 0x477FF000u) return static_cast<std::uint16_t>(sign | 0x7C00u);  // rounds to ≥ 65520: infinity
  if (abs < 0x38800000u) {  // below the smallest normal half: subnormal or zero
    if (abs < 0x33000000u) return static_cast<std::uint16_t>(sign);
    const std::uint32_t mant = (abs & 0x7FFFFFu) | 0x800000u;
    const int shift = 126 - static_cast<int>(abs >> 23);  // 14 .. 24
    const std::uint32_t q = mant >> shift;
    const std::uint32_t rem = mant & ((1u << shift) - 1);
    const std::uint32_t halfway = 1u << (shift - 1);
    const std::uint32_t r = q + ((rem > halfway || (rem == halfway && (q & 1u))) ? 1u : 0u);
    return static_cast<std::uint16_t>(sign | r);
  }
  const std::uint32_t e = (abs >> 23) - 112;  // rebias 127 → 15
  const std::uint32_t m = abs & 0x7FFFFFu;
  std::uint32_t h = (e << 10) | (m >> 13);
  const std::uint32_t rem = m & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) ++h;  // carries into the exponent correctly
  return static_cast<std::uint16_t>(sign | h);
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t e = (h >> 10) & 0x1Fu;
  const std::uint32_t m = h & 0x3FFu;
  if (e == 0) {
    const float v = std::ldexp(static_cast<float>(m), -24);
    return sign ? -v : v;
  }
  if (e == 31) return std::bit_cast<float>(sign | 0x7F800000u | (m << 13));
  return std::bit_cast<float>(sign | ((e + 112) << 23) | (m << 13));
}

const char* to_string(CostEncoding encoding) {
  switch (encoding) {
    case CostEncoding::float32:
      return "float32";
    case CostEncoding::float16:
      return "float16";
    case CostEncoding::log8:
      return "log8";
  }
  return "unknown";
}

std::optional<CostEncoding> parse_cost_encoding(std::string_view text) {
  for (const CostEncoding e : {CostEncoding::float32, CostEncoding::float16, CostEncoding::log8}) {
    if (text == to_string(e)) return e;
  }
  return std::nullopt;
}

Log8Range log8_range(std::span<const float> costs_ms) {
  float lo = std::numeric_limits<float>::infinity(), hi = 0;
  for (const float c : costs_ms) {
    if (c > 0) lo = std::min(lo, c), hi = std::max(hi, c);
  }
  if (hi == 0) return {};
  return {lo, std::log(static_cast<double>(hi) / lo) / (kLog8Top - 1)};
}

std::uint8_t log8_encode(float cost_ms, const Log8Range& range) {
  if (!(cost_ms > 0)) return 0;
  if (range.step == 0) return 1;
  const double steps = std::round((std::log(static_cast<double>(cost_ms)) - std::log(range.lo_ms)) / range.step);
  return static_cast<std::uint8_t>(1 + std::clamp(steps, 0.0, static_cast<double>(kLog8Top - 1)));
}

float log8_decode(std::uint8_t code, const Log8Range& range) {
  if (code == 0) return 0.0f;
  return static_cast<float>(std::exp(std::log(range.lo_ms) + (code - 1) * range.step));
}

std::optional<std::size_t> Trace::find(const JobBox& box) const {
  if (box.brick.value() < 0 || box.brick.index() + 1 >= brick_offset.size()) return std::nullopt;
  const auto first = boxes.begin() + brick_offset[box.brick.index()];
  const auto last = boxes.begin() + brick_offset[box.brick.index() + 1];
  const auto it = std::lower_bound(first, last, box, trace_box_less);
  if (it == last || !(*it == box)) return std::nullopt;
  return static_cast<std::size_t>(it - boxes.begin());
}

std::vector<JobBox> reachable_boxes(const BrickGrid& grid, BrickId brick, int max_depth, const SplitLimits& limits) {
  if (brick.value() < 0 || brick.value() >= grid.brick_count()) {
    throw std::invalid_argument("reachable_boxes: brick " + std::to_string(brick.value()) + " is not in the grid of " +
                                std::to_string(grid.brick_count()) + " bricks");
  }
  if (max_depth < 0)
    throw std::invalid_argument("reachable_boxes: max_depth must be >= 0, got " + std::to_string(max_depth));
  std::vector<JobBox> found{JobBox{brick, {0, 0, 0}, {0, 0, 0}}};
  std::vector<JobBox> frontier = found;
  const Vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int depth = 0; depth < max_depth && !frontier.empty(); ++depth) {
    std::vector<JobBox> next;
    for (const JobBox& box : frontier) {
      const VoxelBox voxels = job_voxels(grid, box);
      // A view direction along axis a makes the rule pick a whenever a is among the tied longest edges (and the
      // lowest tied axis otherwise), so these three calls give every axis some frame's view can choose.
      for (const Vec3& view : axes) {
        const int axis = split_axis(voxels, view);
        if (!can_split(voxels, depth, axis, limits)) continue;
        for (const JobBox& child : split_job(box, axis)) next.push_back(child);
      }
    }
    std::sort(next.begin(), next.end(), trace_box_less);
    next.erase(std::unique(next.begin(), next.end()), next.end());
    found.insert(found.end(), next.begin(), next.end());
    frontier = std::move(next);
  }
  return found;
}

void write_trace(const std::string& path, const Trace& trace) { write_trace(path, trace, CostEncoding::float32); }

void write_trace(const std::string& path, const Trace& t, CostEncoding encoding) {
  check_structure(path, t);
  if (!parse_cost_encoding(to_string(encoding))) fail(path, "unknown cost encoding");
  const std::string text = header_text(t.header);
  std::vector<std::uint8_t> out(kFixedBytes, 0);
  std::memcpy(out.data(), kMagic, 8);
  const std::uint32_t fixed[7] = {kVersion,
                                  static_cast<std::uint32_t>(encoding),
                                  static_cast<std::uint32_t>(t.frames),
                                  static_cast<std::uint32_t>(t.boxes.size()),
                                  static_cast<std::uint32_t>(t.brick_offset.size() - 1),
                                  static_cast<std::uint32_t>(t.poses.size()),
                                  static_cast<std::uint32_t>(text.size())};
  std::memcpy(out.data() + 8, fixed, sizeof fixed);
  out.insert(out.end(), text.begin(), text.end());
  out.resize(pad8(out.size()), 0);
  for (const JobBox& b : t.boxes) {
    append(out, static_cast<std::uint32_t>(b.brick.value()));
    for (int a = 0; a < 3; ++a) append(out, b.level[a]);
    append(out, std::uint8_t{0});
    for (int a = 0; a < 3; ++a) append(out, static_cast<std::uint16_t>(b.index[a]));
    append(out, std::uint16_t{0});
  }
  for (const std::int32_t o : t.brick_offset) append(out, static_cast<std::uint32_t>(o));
  out.resize(pad8(out.size()), 0);
  for (const CameraPose& p : t.poses) {
    for (const double v : {p.eye.x, p.eye.y, p.eye.z, p.focus.x, p.focus.y, p.focus.z}) append(out, v);
  }
  if (encoding == CostEncoding::float32) {
    for (const float c : t.cost_ms) append(out, c);
  } else if (encoding == CostEncoding::log8) {
    const Log8Range range = log8_range(t.cost_ms);
    append(out, range.lo_ms);
    append(out, range.step);
    for (const float c : t.cost_ms) append(out, log8_encode(c, range));
  } else {
    for (std::size_t i = 0; i < t.cost_ms.size(); ++i) {
      const std::uint16_t h = float_to_half(t.cost_ms[i]);
      if ((h & 0x7C00u) == 0x7C00u) {
        fail(path, "cost " + std::to_string(t.cost_ms[i]) + " ms (frame " + std::to_string(i / t.boxes.size()) +
                       ") does not fit float16 (largest 65504): write float32");
      }
      append(out, h);
    }
  }
  const std::uint32_t crc = crc32(std::span<const std::uint8_t>(out).subspan(kFixedBytes));
  std::memcpy(out.data() + 36, &crc, 4);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) fail(path, "cannot open for writing");
  f.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
  f.close();
  if (!f) fail(path, "write failed");
}

namespace {

// What the 40 fixed bytes say, checked against the file's size.
struct Layout {
  std::uint32_t encoding{0};
  std::uint64_t frames{0}, boxes{0}, bricks{0}, poses{0}, header_bytes{0};
  std::uint64_t boxes_at{0}, offsets_at{0}, poses_at{0}, range_at{0}, costs_at{0};
};

// A log8 file's range, checked so that every code decodes to a finite float32 cost and code 1 to a positive one.
void check_log8_range(const std::string& path, const Log8Range& r) {
  if (!(std::isfinite(r.lo_ms) && r.lo_ms >= std::numeric_limits<float>::denorm_min() &&
        r.lo_ms <= std::numeric_limits<float>::max())) {
    fail(path, "log8 cost range: expected lo_ms a positive number float32 holds, got " + number_text(r.lo_ms));
  }
  if (!(std::isfinite(r.step) && r.step >= 0)) {
    fail(path, "log8 cost range: expected step a finite number >= 0, got " + number_text(r.step));
  }
  const double top = std::exp(std::log(r.lo_ms) + (kLog8Top - 1) * r.step);
  if (!(top <= std::numeric_limits<float>::max())) {
    fail(path, "log8 cost range: expected code 255 within float32, got lo_ms " + number_text(r.lo_ms) + " and step " +
                   number_text(r.step) + " (" + number_text(top) + " ms)");
  }
}

Layout check_layout(const std::string& path, const std::uint8_t* fixed, std::uint64_t file_size) {
  if (file_size < kFixedBytes) {
    fail(path, "truncated: " + std::to_string(file_size) + " bytes is shorter than the 40-byte fixed header");
  }
  if (std::memcmp(fixed, kMagic, 8) != 0) fail(path, "not a brickyard trace (magic 'BRICKYTR' missing)");
  const auto u32 = [&](std::size_t off) { return load<std::uint32_t>(fixed + off); };
  const std::uint32_t version = u32(8);
  if (version != kVersion) {
    fail(path, "trace format version " + std::to_string(version) + ", this brickyard reads version " +
                   std::to_string(kVersion));
  }
  Layout l;
  l.encoding = u32(12);
  if (l.encoding < 1 || l.encoding > 3) {
    fail(path,
         "unknown cost encoding " + std::to_string(l.encoding) + " (expected 1 = float32, 2 = float16 or 3 = log8)");
  }
  l.frames = u32(16), l.boxes = u32(20), l.bricks = u32(24), l.poses = u32(28), l.header_bytes = u32(32);
  if (l.poses != 0 && l.poses != l.frames)
    fail(path, "pose count " + std::to_string(l.poses) + " is neither 0 nor the frame count");
  const std::uint64_t cost_size = l.encoding == 1 ? 4 : l.encoding == 2 ? 2 : 1;
  l.boxes_at = pad8(kFixedBytes + l.header_bytes);
  l.offsets_at = l.boxes_at + kBoxBytes * l.boxes;
  l.poses_at = pad8(l.offsets_at + 4 * (l.bricks + 1));
  l.range_at = l.poses_at + kPoseBytes * l.poses;
  l.costs_at = l.range_at + (l.encoding == 3 ? kLog8RangeBytes : 0);
  const std::uint64_t expected = l.costs_at + cost_size * l.frames * l.boxes;
  if (file_size != expected) {
    fail(path, std::string(file_size < expected ? "truncated" : "too long") + ": the header's sizes (" +
                   std::to_string(l.frames) + " frames, " + std::to_string(l.boxes) + " boxes, " +
                   std::to_string(l.bricks) + " bricks) need " + std::to_string(expected) + " bytes, the file has " +
                   std::to_string(file_size));
  }
  return l;
}

std::ifstream open_trace(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, not a trace file");
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open for reading");
  return f;
}

}  // namespace

TraceSummary read_trace_summary(const std::string& path) {
  std::ifstream f = open_trace(path);
  std::error_code ec;
  const auto size = static_cast<std::uint64_t>(std::filesystem::file_size(path, ec));
  std::array<std::uint8_t, kFixedBytes> fixed{};
  f.read(reinterpret_cast<char*>(fixed.data()), kFixedBytes);
  const Layout l = check_layout(path, fixed.data(), f ? size : static_cast<std::uint64_t>(f.gcount()));
  std::string text(l.header_bytes, '\0');
  f.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (!f) fail(path, "read failed");
  TraceSummary s{parse_header(path, text), static_cast<std::int32_t>(l.frames), CostEncoding{l.encoding}};
  check_header(path, s.header);
  check_frames(path, s.header, s.frames);
  return s;
}

Trace read_trace(const std::string& path) {
  std::ifstream f = open_trace(path);
  const std::vector<std::uint8_t> in((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const Layout l = check_layout(path, in.data(), in.size());  // reads the fixed bytes only once the size allows
  const std::uint32_t enc = l.encoding;
  const std::uint64_t frames = l.frames, boxes = l.boxes, bricks = l.bricks, poses = l.poses, hdr = l.header_bytes;
  const std::uint64_t boxes_at = l.boxes_at, offsets_at = l.offsets_at, poses_at = l.poses_at, costs_at = l.costs_at;
  const auto u32 = [&](std::size_t off) { return load<std::uint32_t>(in.data() + off); };
  const std::uint32_t crc = crc32(std::span<const std::uint8_t>(in).subspan(kFixedBytes));
  if (crc != u32(36)) fail(path, "checksum mismatch: the file is corrupted");
  Trace t;
  t.header = parse_header(path, std::string(reinterpret_cast<const char*>(in.data() + kFixedBytes), hdr));
  t.frames = static_cast<std::int32_t>(frames);
  t.boxes.resize(boxes);
  for (std::uint64_t i = 0; i < boxes; ++i) {
    const std::uint8_t* p = in.data() + boxes_at + kBoxBytes * i;
    JobBox& b = t.boxes[i];
    b.brick = BrickId(static_cast<std::int32_t>(load<std::uint32_t>(p)));
    for (int a = 0; a < 3; ++a) {
      b.level[a] = p[4 + a];
      b.index[a] = load<std::uint16_t>(p + 8 + 2 * a);
    }
  }
  t.brick_offset.resize(bricks + 1);
  for (std::uint64_t i = 0; i <= bricks; ++i) {
    t.brick_offset[i] = static_cast<std::int32_t>(u32(offsets_at + 4 * i));
  }
  t.poses.resize(poses);
  for (std::uint64_t i = 0; i < poses; ++i) {
    const std::uint8_t* p = in.data() + poses_at + kPoseBytes * i;
    double v[6];
    std::memcpy(v, p, sizeof v);
    t.poses[i] = {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
  }
  t.cost_ms.resize(frames * boxes);
  const std::uint8_t* c = in.data() + costs_at;
  if (enc == static_cast<std::uint32_t>(CostEncoding::log8)) {
    const Log8Range range{load<double>(in.data() + l.range_at), load<double>(in.data() + l.range_at + 8)};
    check_log8_range(path, range);
    std::array<float, kLog8Top + 1> decoded{};
    for (int code = 0; code <= kLog8Top; ++code) decoded[code] = log8_decode(static_cast<std::uint8_t>(code), range);
    for (std::uint64_t i = 0; i < frames * boxes; ++i) t.cost_ms[i] = decoded[c[i]];
  } else {
    for (std::uint64_t i = 0; i < frames * boxes; ++i) {
      t.cost_ms[i] = enc == 1 ? load<float>(c + 4 * i) : half_to_float(load<std::uint16_t>(c + 2 * i));
    }
  }
  check_structure(path, t);
  return t;
}

}  // namespace brickyard
