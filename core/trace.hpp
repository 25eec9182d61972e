#pragma once
// A trace: for every frame of a camera path and every brick, the render time of every job box the split rule can
// produce there up to depth K (all tie-breaking orders), keyed by the box's dyadic identity. Written by the GPU
// (`brickyard trace`), read by the simulator. The on-disk format is documented in data/README.md:
//
//   offset  size  field (little endian)
//   0       8     magic "BRICKYTR"
//   8       4     u32 version (1)
//   12      4     u32 cost encoding: 1 = float32 ms, 2 = float16 ms (IEEE binary16), 3 = log8 (one byte, see Log8Range)
//   16      4     u32 frames F            20  4  u32 boxes B            24  4  u32 bricks N
//   28      4     u32 poses P (0 or F)    32  4  u32 header bytes H     36  4  u32 CRC-32 of bytes [40, end)
//   40      H     header: UTF-8 lines "key=value" (backslash escapes \\ and \n), see TraceHeader
//   ...           zero padding to a multiple of 8
//           16·B  boxes: u32 brick, u8 level[3], u8 0, u16 index[3], u16 0
//           4·(N+1) brick_offset (u32), then zero padding to a multiple of 8
//           48·P  poses: f64 eye[3], f64 focus[3] per frame
//           log8 only: f64 lo_ms, f64 step (the file's Log8Range)
//           F·B·s costs, frame-major (s = 4, 2 or 1 bytes)
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/job_tree.hpp"

namespace brickyard {

class TraceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TraceHeader {
  // Provenance.
  std::string gpu;                // e.g. "NVIDIA H100 80GB HBM3"
  std::string driver;             // driver version
  std::string cuda;               // CUDA runtime version
  std::string date;               // ISO 8601
  std::string command;            // the exact command line
  std::string volume_source;      // e.g. "synthetic:shells seed=1" or a file name
  std::string transfer_function;  // a name or description
  std::string renderer;           // raycaster settings and timing method (early termination, warm-up, ...)
  std::string encoded_from;       // set by `brickyard trace-encode`: the encoding and file the costs were converted
                                  // from (empty: as captured); written only when set
  // What was rendered.
  Extent3 volume{};
  int voxel_bytes{2};
  std::int64_t brick_size{0};
  int image_width{0}, image_height{0};
  double fov_y_deg{0};
  double step{1.0};
  CameraPathParams camera{};  // includes the camera seed and frame count
  int max_depth{0};           // K
  SplitLimits limits{};       // min_edge used when enumerating boxes
};

struct Trace {
  TraceHeader header;
  std::vector<JobBox> boxes;               // grouped by brick, ascending brick id
  std::vector<std::int32_t> brick_offset;  // boxes of brick b: [brick_offset[b], brick_offset[b + 1])
  std::int32_t frames{0};
  std::vector<float> cost_ms;     // frames × boxes.size(), frame-major
  std::vector<CameraPose> poses;  // the camera of each frame as measured (empty: not recorded)

  [[nodiscard]] float cost(std::int32_t frame, std::size_t box) const {
    return cost_ms[static_cast<std::size_t>(frame) * boxes.size() + box];
  }
  // Index of a box in `boxes`, or nullopt when the trace does not have it (deeper than K, or never reachable).
  [[nodiscard]] std::optional<std::size_t> find(const JobBox& box) const;
};

// Every box the split rule can reach from the brick's box within max_depth levels, over all tie-breaking orders,
// respecting limits.min_edge; the root first, then by depth, then by identity.
std::vector<JobBox> reachable_boxes(const BrickGrid& grid, BrickId brick, int max_depth, const SplitLimits& limits);

// How costs are stored: float32 keeps every value exactly; float16 (relative rounding ≤ 2^-11, largest 65504 ms)
// halves the size, which the 5000-frame traces of data/ need; log8 halves it again, rounding to one of 255 steps in
// log space over the file's own range of positive costs (relative rounding ≤ exp(step/2) − 1, 0.85% for a range of
// 73x), for traces whose float16 costs no longer fit data/.
enum class CostEncoding : std::uint32_t { float32 = 1, float16 = 2, log8 = 3 };
// "float32", "float16", "log8"; and back (nullopt for any other text).
const char* to_string(CostEncoding encoding);
std::optional<CostEncoding> parse_cost_encoding(std::string_view text);

// The range of a log8 trace: code 0 is a cost of 0, code c in 1..255 is exp(ln lo_ms + (c − 1)·step) ms, rounded to
// float32. The writer takes lo_ms the smallest positive cost and step = ln(hi/lo)/254 with hi the largest, so that
// code 1 is lo and code 255 is hi; a trace without a positive cost stores {1, 0}.
struct Log8Range {
  double lo_ms{1.0};
  double step{0.0};
};
Log8Range log8_range(std::span<const float> costs_ms);
// The code nearest in log space (0 for a cost of 0; costs outside the range take its end codes).
std::uint8_t log8_encode(float cost_ms, const Log8Range& range);
float log8_decode(std::uint8_t code, const Log8Range& range);

// Throws TraceError("PATH: what is wrong") for an inconsistent trace (sizes, box order, a negative or non-finite
// cost, one float16 cannot hold) or a failed write.
void write_trace(const std::string& path, const Trace& trace);  // float32
void write_trace(const std::string& path, const Trace& trace, CostEncoding encoding);
// Validates magic, version, sizes and checksum; throws TraceError("PATH: what is wrong") otherwise.
Trace read_trace(const std::string& path);

// A trace's header and frame count without its boxes and costs: magic, version, the sizes against the file's size
// and the header's values are checked, the checksum is not (read_trace checks it, reading the whole file).
struct TraceSummary {
  TraceHeader header;
  std::int32_t frames{0};
  CostEncoding encoding{CostEncoding::float32};
};
TraceSummary read_trace_summary(const std::string& path);

// The order of boxes within a brick in a trace: depth, then levels (x, y, z), then indices (x, y, z).
bool trace_box_less(const JobBox& a, const JobBox& b);

// CRC-32 (IEEE 802.3, as zlib and PNG compute it), continued from `crc`.
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);
// IEEE binary16 conversions, round to nearest even.
std::uint16_t float_to_half(float f);
float half_to_float(std::uint16_t h);

}  // namespace brickyard
