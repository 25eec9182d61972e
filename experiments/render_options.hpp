#pragma once
// The experiment file's "render" section: what `brickyard render` needs beyond the simulated scene (the volume's
// voxels, the transfer function, the renderer's threads, which frames become PNGs). `brickyard run` validates the
// section and ignores it. Every key is in experiments/README.md.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "experiments/json_input.hpp"
#include "gpu/volume.hpp"
#include "sim/scene.hpp"

namespace brickyard {

enum class RenderBackend { automatic, cpu, gpu };

struct RenderOptions {
  gpu::ProceduralSpec volume{};             // the procedural volume of scene.volume (its kind and noise seed)
  std::string volume_file;                  // else a volume file of scene.volume (empty: the procedural volume)
  std::string tf{"ct"};                     // transfer function: ct, ml or ramp
  double ert{0.99};                         // early ray termination opacity within a job, (0, 1]; 1 disables it
  int threads{1};                           // CPU reference raycaster: threads per rank that render one job together
  std::vector<std::int32_t> png_frames{0};  // frames the compositing rank writes as PNG (with --out)
  RenderBackend backend{RenderBackend::automatic};
  // MiB a rank may fill with its bricks as its renderer stores them; 0: what the machine has (the GPU's free memory,
  // or the host's available memory shared by the ranks on the node).
  std::int64_t memory_mib{0};
};

// Reads the section; InputError "SOURCE: /render/KEY: expected …, got …" for a bad or unknown key, or for a
// procedural source or seed beside a volume file. volume_file is relative to `base_dir` (the experiment file's
// folder). Frames are checked against camera.frames by the command, which knows the point.
RenderOptions read_render_options(const Json& value, const JsonWhere& where, const std::string& base_dir = {});
// One key of the section from its JSON value, as the file gives it (a path relative to `base_dir`).
void read_render_key(RenderOptions& options, std::string_view key, const Json& value, const JsonWhere& at,
                     const std::string& base_dir);
// `brickyard render --set render.KEY=VALUE`, in order, each read as in the file (a path relative to the working
// directory), errors naming "--set render.KEY". A volume_file set so replaces the file's procedural volume, a source
// or volume_seed the file's volume_file; sets of both kinds are refused.
struct RenderSet {
  std::string key;  // without "render."
  Json value;
};
void apply_render_sets(RenderOptions& options, std::span<const RenderSet> sets);
// The voxel type of scene.voxel_bytes (1, 2 or 4 bytes: uint8, uint16, float32).
gpu::VoxelType scene_voxel_type(const SceneParams& scene);
// The options' volume file opened (no voxel read) and checked against the scene: its extent scene.volume, its voxels
// of scene.voxel_bytes bytes. Throws std::invalid_argument "/render/volume_file: expected …, got …" for a file it
// cannot open or parse, one whose size is not its voxels', or one of another extent or type.
gpu::VolumeFile open_render_volume(const RenderOptions& options, const SceneParams& scene);
// The section in its own form, every key present (config.json).
Json render_options_json(const RenderOptions& options);
std::string_view to_string(RenderBackend b);

}  // namespace brickyard
