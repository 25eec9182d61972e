#pragma once
// The options `brickyard trace` and `brickyard render-frame` share: the volume (procedural or a file), the bricks,
// the image, the renderer and the camera path; and building a raycaster from them (GPU, or the CPU reference).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "experiments/cli.hpp"
#include "gpu/cpu_raycaster.hpp"
#include "gpu/raycaster.hpp"
#include "gpu/render.hpp"
#include "gpu/volume.hpp"

namespace brickyard {

struct GpuScene {
  Extent3 volume{1024, 1024, 1024};
  gpu::VoxelType voxel_type{gpu::VoxelType::uint16};
  std::optional<gpu::ProceduralSpec> procedural{gpu::ProceduralSpec{}};  // empty: volume_file
  std::string volume_file;
  std::int64_t brick_size{352};
  int image_width{1024}, image_height{1024};
  double fov_y_deg{30};
  gpu::RenderSettings render;
  int unroll{4};
  gpu::KernelShape kernel_shape{gpu::kKernelShapes[0]};
  gpu::RayOrder ray_order;
  bool use_gpu{true};
  CameraPathParams camera;
  [[nodiscard]] std::string volume_source() const;
};

// Adds the shared options to `options`.
void add_gpu_scene_options(po::options_description& options);
// Reads them back; InputError one-liners for bad values. A --volume-file sets volume and voxel type from the file's
// name or NRRD header.
GpuScene read_gpu_scene(const po::variables_map& vm, const std::string& command);
// The files the scene options read (--volume-file and a detached NRRD header's data file), which no output may be.
std::vector<std::string> scene_input_files(const po::variables_map& vm);

// The raycaster of the scene: exactly one of the two is set (the GPU one when use_gpu).
struct SceneRaycaster {
  std::unique_ptr<gpu::Raycaster> gpu;
  std::unique_ptr<gpu::CpuRaycaster> cpu;
};
SceneRaycaster make_scene_raycaster(const GpuScene& scene);

// "brickyard trace --frames 50 ...", the exact command for provenance.
std::string command_line(const std::string& command, int argc, char** argv);

}  // namespace brickyard
