#pragma once
// A trace: for every frame of a camera path and every brick, the render time of every job box the split rule can
// produce there up to depth K (all tie-breaking orders), keyed by the box's dyadic identity. Written by the GPU
// (`brickyard trace`), read by the simulator. The on-disk format is documented in data/README.md.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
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
  std::vector<JobBox> boxes;              // grouped by brick, ascending brick id
  std::vector<std::int32_t> brick_offset; // boxes of brick b: [brick_offset[b], brick_offset[b + 1])
  std::int32_t frames{0};
  std::vector<float> cost_ms;             // frames × boxes.size(), frame-major

  [[nodiscard]] float cost(std::int32_t frame, std::size_t box) const {
    return cost_ms[static_cast<std::size_t>(frame) * boxes.size() + box];
  }
  // Index of a box in `boxes`, or nullopt when the trace does not have it (deeper than K, or never reachable).
  [[nodiscard]] std::optional<std::size_t> find(const JobBox& box) const;
};

// Every box the split rule can reach from the brick's box within max_depth levels, over all tie-breaking orders,
// respecting limits.min_edge; the root first, then by depth, then by identity.
std::vector<JobBox> reachable_boxes(const BrickGrid& grid, BrickId brick, int max_depth, const SplitLimits& limits);

void write_trace(const std::string& path, const Trace& trace);
// Validates magic, version, sizes and checksum; throws TraceError("PATH: what is wrong") otherwise.
Trace read_trace(const std::string& path);

}  // namespace brickyard
