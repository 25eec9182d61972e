#pragma once
// What a scene looks like to every cost source: the volume and its bricks, the image and the view angle, the ray
// step. SimConfig holds it (sim/scene.hpp); the model's and the rungs' parameters are one (sim/model_trace.hpp,
// sim/rung_costs.hpp), and a trace they build records it in its header, so that a new scene field is added here.
#include <cstdint>

#include "core/brick_grid.hpp"
#include "core/trace.hpp"

namespace brickyard {

struct SceneParams {
  Extent3 volume{1024, 1024, 1024};
  int voxel_bytes{2};
  std::int64_t brick_size{352};
  int image_width{1024};
  int image_height{1024};
  double fov_y_deg{30};
  double step{1.0};  // ray step in voxels
  // Every field compared exactly.
  friend bool operator==(const SceneParams&, const SceneParams&) = default;
};

// Writes the scene into the header's fields of what was rendered (the camera path and split limits are the caller's).
inline void set_scene(TraceHeader& h, const SceneParams& scene) {
  h.volume = scene.volume;
  h.voxel_bytes = scene.voxel_bytes;
  h.brick_size = scene.brick_size;
  h.image_width = scene.image_width;
  h.image_height = scene.image_height;
  h.fov_y_deg = scene.fov_y_deg;
  h.step = scene.step;
}

}  // namespace brickyard
