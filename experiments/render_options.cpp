#include "experiments/render_options.hpp"

#include <stdexcept>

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

RenderOptions read_render_options(const Json& value, const JsonWhere& where) {
  read_object(value, where);
  check_keys(value, where, {"source", "volume_seed", "tf", "ert", "threads", "png_frames", "backend", "memory_mib"});
  RenderOptions o;
  for (const auto& [key, v] : value.items()) {
    const JsonWhere at = where / key;
    if (key == "source") {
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
    }
  }
  return o;
}

Json render_options_json(const RenderOptions& o) {
  return Json{{"source", std::string(gpu::to_string(o.volume.kind))},
              {"volume_seed", o.volume.seed},
              {"tf", o.tf},
              {"ert", o.ert},
              {"threads", o.threads},
              {"png_frames", o.png_frames},
              {"backend", std::string(to_string(o.backend))},
              {"memory_mib", o.memory_mib}};
}

}  // namespace brickyard
