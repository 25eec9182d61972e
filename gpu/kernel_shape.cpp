// Names of the job kernels' thread shapes (gpu/raycaster.hpp), for the command line and the speed benchmark.
#include <stdexcept>
#include <string>

#include "gpu/raycaster.hpp"

namespace brickyard::gpu {

std::string to_string(const KernelShape& s) {
  return std::to_string(s.block_x) + "x" + std::to_string(s.block_y) + (s.morton ? "-morton" : "");
}

std::string to_string(const RayOrder& o) {
  if (o.line_axis == kAutoLine) return o.track ? "auto-track" : "auto";
  const auto axis = [](int a) { return std::string(1, static_cast<char>('x' + a)); };
  return (o.line_axis < 0 ? std::string("tiles") : "line-" + axis(o.line_axis)) +
         (o.sync_axis >= 0 ? (o.track ? "-track-" : "-sync-") + axis(o.sync_axis) : std::string());
}

namespace {
// Tiles with or without a sync axis (not tracking), auto (tracking or not), or a line axis with no sync axis or
// another one (tracking or not).
bool valid(const RayOrder& o) {
  if (o.line_axis == -1) return o.sync_axis >= -1 && o.sync_axis <= 2 && !o.track;
  if (o.line_axis == kAutoLine) return o.sync_axis == -1;
  return o.line_axis >= 0 && o.line_axis <= 2 && o.sync_axis >= -1 && o.sync_axis <= 2 && o.sync_axis != o.line_axis &&
         (o.sync_axis >= 0 || !o.track);
}
}  // namespace

void check_ray_order(const RayOrder& o) {
  if (!valid(o)) {
    throw std::invalid_argument(
        "ray order (line axis " + std::to_string(o.line_axis) + ", sync axis " + std::to_string(o.sync_axis) +
        (o.track ? ", track" : "") +
        "): expected tiles (-1) with no sync axis (-1) or any axis 0..2, auto (3, -1), or a line "
        "axis 0..2 with no sync axis (-1) or another axis 0..2; track only with auto or a "
        "line and its sync axis");
  }
}

RayOrder parse_ray_order(const std::string& name) {
  for (int line = -1; line <= kAutoLine; ++line) {
    for (int sync = -1; sync < 3; ++sync) {
      for (const bool track : {false, true}) {
        const RayOrder o{line, sync, track};
        if (valid(o) && to_string(o) == name) return o;
      }
    }
  }
  throw std::invalid_argument(
      "expected tiles, tiles-sync-B, auto, auto-track, line-A, line-A-sync-B or line-A-track-B with axes A and B "
      "among x, y, z and B other than A, got '" +
      name + "'");
}

KernelShape parse_kernel_shape(const std::string& name) {
  std::string known;
  for (const KernelShape& s : kKernelShapes) {
    if (to_string(s) == name) return s;
    known += (known.empty() ? "" : ", ") + to_string(s);
  }
  throw std::invalid_argument("expected one of " + known + ", got '" + name + "'");
}

}  // namespace brickyard::gpu
