#include "experiments/render_options.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "gpu/transfer_function.hpp"

namespace brickyard {

std::string_view to_string(RenderBackend b) {
  switch (b) {
    case RenderBackend::automatic:
      return "auto";
    case RenderBackend::cpu:
      return "cpu";
    case RenderBackend::gpu:
      return "gpu";
  }
  return "?";
}

namespace {
const std::vector<std::string> kRenderKeys{"source",  "volume_seed", "volume_file", "tf",        "ert",
                                           "threads", "png_frames",  "backend",     "memory_mib"};
}  // namespace

void read_render_key(RenderOptions& o, std::string_view key, const Json& v, const JsonWhere& at,
                     const std::string& base_dir) {
  if (key == "volume_file") {
    o.volume_file = read_path(v, at, base_dir);
    if (o.volume_file.empty()) at.fail("a volume file (NAME_XxYxZ_TYPE.raw, .nhdr or .nrrd)", v);
  } else if (key == "source") {
    o.volume.kind = gpu::parse_procedural_kind(read_choice(v, at, {"shells", "marschner-lobb"}));
  } else if (key == "volume_seed") {
    o.volume.seed = read_seed(v, at);
  } else if (key == "tf") {
    o.tf = read_choice(v, at, {"ct", "ml", "ramp"});
  } else if (key == "ert") {
    o.ert = read_number(v, at, 0.0, true, 1.0);
  } else if (key == "threads") {
    o.threads = static_cast<int>(read_int(v, at, 1, 1024));
  } else if (key == "png_frames") {
    read_array(v, at);
    o.png_frames.clear();
    for (std::size_t i = 0; i < v.size(); ++i) {
      o.png_frames.push_back(static_cast<std::int32_t>(read_int(v[i], at / i, 0, 100'000'000)));
    }
  } else if (key == "memory_mib") {
    o.memory_mib = read_int(v, at, 0, std::int64_t{1} << 40);
  } else if (key == "backend") {
    const std::string b = read_choice(v, at, {"auto", "cpu", "gpu"});
    o.backend = b == "cpu" ? RenderBackend::cpu : (b == "gpu" ? RenderBackend::gpu : RenderBackend::automatic);
  } else {
    fail_unknown_key(at, key, kRenderKeys);
  }
}

void apply_render_sets(RenderOptions& o, std::span<const RenderSet> sets) {
  const RenderSet* file = nullptr;
  const RenderSet* procedural = nullptr;
  for (const RenderSet& set : sets) {
    const JsonWhere at("--set render." + set.key);
    read_render_key(o, set.key, set.value, at, {});
    if (set.key == "volume_file") {
      file = &set;
      o.volume = gpu::ProceduralSpec{};
    } else if (set.key == "source" || set.key == "volume_seed") {
      procedural = &set;
      o.volume_file.clear();
    }
    if (file != nullptr && procedural != nullptr) {
      at.fail_text("either render.volume_file or a procedural render." + procedural->key,
                   "both (--set render.volume_file and --set render." + procedural->key + ")");
    }
  }
}

RenderOptions read_render_options(const Json& value, const JsonWhere& where, const std::string& base_dir) {
  read_object(value, where);
  for (const auto& [key, v] : value.items()) {
    if (std::find(kRenderKeys.begin(), kRenderKeys.end(), key) == kRenderKeys.end())
      fail_unknown_key(where / key, key, kRenderKeys);
  }
  RenderOptions o;
  for (const auto& [key, v] : value.items()) {
    const JsonWhere at = where / key;
    if (value.contains("volume_file") && (key == "source" || key == "volume_seed")) {
      at.fail("no procedural " + key + " beside volume_file (the file holds the voxels)", v);
    }
    read_render_key(o, key, v, at, base_dir);
  }
  return o;
}

Json render_options_json(const RenderOptions& o) {
  Json j = o.volume_file.empty()
               ? Json{{"source", std::string(gpu::to_string(o.volume.kind))}, {"volume_seed", o.volume.seed}}
               : Json{{"volume_file", o.volume_file}};
  j.update(Json{{"tf", o.tf},
                {"ert", o.ert},
                {"threads", o.threads},
                {"png_frames", o.png_frames},
                {"backend", std::string(to_string(o.backend))},
                {"memory_mib", o.memory_mib}});
  return j;
}

gpu::VoxelType scene_voxel_type(const SceneParams& scene) {
  switch (scene.voxel_bytes) {
    case 1:
      return gpu::VoxelType::uint8;
    case 2:
      return gpu::VoxelType::uint16;
    default:
      return gpu::VoxelType::float32;
  }
}

gpu::VolumeFile open_render_volume(const RenderOptions& options, const SceneParams& scene) {
  const std::string where = "/render/volume_file: expected ";
  gpu::VolumeFile file;
  try {
    file = gpu::open_volume_file(options.volume_file);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(
        where + "a readable volume file (NAME_XxYxZ_TYPE.raw, or a .nhdr or .nrrd header with raw encoding), got " +
        e.what());
  }
  const auto text = [](Extent3 e, std::string_view type) {
    return std::to_string(e.x) + "x" + std::to_string(e.y) + "x" + std::to_string(e.z) + " " + std::string(type);
  };
  if (!(file.extent == scene.volume) || file.type != scene_voxel_type(scene)) {
    throw std::invalid_argument(where + "a volume of " + text(scene.volume, gpu::to_string(scene_voxel_type(scene))) +
                                " voxels (scene.volume, scene.voxel_bytes " + std::to_string(scene.voxel_bytes) +
                                "), got " + text(file.extent, gpu::to_string(file.type)) + " in " + file.path);
  }
  return file;
}

}  // namespace brickyard
