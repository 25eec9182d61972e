#pragma once
// What a render needs besides the volume, shared by the CPU reference and the GPU raycaster.
#include <string>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/ids.hpp"
#include "gpu/ray_math.hpp"
#include "gpu/transfer_function.hpp"

namespace brickyard::gpu {

struct RenderSettings {
  double step{1.0};  // ray step in voxels; the transfer function must be tabulated for the same step
  // Early ray termination once a job's accumulated opacity reaches this value; ≥ 1 disables it. It is local to a
  // job (a job cannot know what lies in front of it), as in any sort-last renderer.
  double ert_opacity{1.0};
  TransferFunction tf{make_transfer_function("ct", 1.0)};
};

// One job: a box of voxels inside one brick (a brick's whole box, or a dyadic sub-box of it).
struct JobSpec {
  BrickId brick{0};
  VoxelBox box;
};

template <class R>
RayCamera<R> to_ray_camera(const Camera& cam) {
  const auto v = [](Vec3 a) { return V3<R>{static_cast<R>(a.x), static_cast<R>(a.y), static_cast<R>(a.z)}; };
  return {v(cam.eye), v(cam.forward), v(cam.right), v(cam.up), static_cast<R>(cam.pixel_scale()),
          cam.width,  cam.height};
}

// Transmittance below which a ray stops (ert_opacity ≥ 1: never).
inline float ert_transmittance(const RenderSettings& s) {
  return s.ert_opacity >= 1.0 ? -1.0f : static_cast<float>(1.0 - s.ert_opacity);
}

}  // namespace brickyard::gpu
