#pragma once
// Pinhole camera and the camera path of Sec. 6. World coordinates are voxel units; the volume occupies
// [0,X]×[0,Y]×[0,Z].
#include <cstdint>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/vec3.hpp"

namespace brickyard {

struct CameraPose {
  Vec3 eye;
  Vec3 focus;
  friend constexpr bool operator==(const CameraPose&, const CameraPose&) = default;
};

struct Camera {
  Vec3 eye;
  Vec3 forward;  // unit, towards the focus
  Vec3 right;    // unit
  Vec3 up;       // unit, right × forward ... see camera.cpp
  double fov_y_deg{45};
  int width{1024};
  int height{1024};

  // Unit direction of the ray through pixel centre (px + 0.5, py + 0.5); py = 0 is the top row.
  [[nodiscard]] Vec3 ray_dir(double px, double py) const;
};

// World up is +z unless the view is nearly parallel to it, then +y.
Camera make_camera(const CameraPose& pose, double fov_y_deg, int width, int height);

struct CameraPathParams {
  Extent3 volume{1024, 1024, 1024};
  int frames{5000};
  std::uint64_t seed{1};
  int candidates{5};
  // The eye stays outside the volume and within max_distance × (volume diagonal) of its centre.
  double max_distance{1.0};
  // Each step of eye and of focus is at most max_step × (volume diagonal).
  double max_step{0.01};
};

// Farthest-point random walk: per frame, of `candidates` random steps that respect the constraints, the one whose
// new position lies farthest from its nearest earlier position; eye and focus each move so. Deterministic in seed.
// Throws std::invalid_argument for parameters that admit no valid position.
std::vector<CameraPose> camera_path(const CameraPathParams& params);

}  // namespace brickyard
