#pragma once
// The experiment file's "render" section: what `brickyard render` needs beyond the simulated scene (the volume's
// voxels, the transfer function, the renderer's threads, which frames become PNGs). `brickyard run` validates the
// section and ignores it. Every key is in experiments/README.md.
#include <cstdint>
#include <string>
#include <vector>

#include "experiments/json_input.hpp"
#include "gpu/volume.hpp"

namespace brickyard {

enum class RenderBackend { automatic, cpu, gpu };

struct RenderOptions {
  gpu::ProceduralSpec volume{};             // the procedural volume of scene.volume (its kind and noise seed)
  std::string tf{"ct"};                     // transfer function: ct, ml or ramp
  double ert{0.99};                         // early ray termination opacity within a job, (0, 1]; 1 disables it
  int threads{1};                           // CPU reference raycaster: threads per rank that render one job together
  std::vector<std::int32_t> png_frames{0};  // frames the compositing rank writes as PNG (with --out)
  RenderBackend backend{RenderBackend::automatic};
  // MiB a rank may fill with its bricks as its renderer stores them; 0: what the machine has (the GPU's free memory,
  // or the host's available memory shared by the ranks on the node).
  std::int64_t memory_mib{0};
};

// Reads the section; InputError "SOURCE: /render/KEY: expected …, got …" for a bad or unknown key. Frames are
// checked against camera.frames by the command, which knows the point.
RenderOptions read_render_options(const Json& value, const JsonWhere& where);
// The section in its own form, every key present (config.json).
Json render_options_json(const RenderOptions& options);
std::string_view to_string(RenderBackend b);

}  // namespace brickyard
