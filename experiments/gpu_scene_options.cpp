#include "experiments/gpu_scene_options.hpp"

#include <charconv>
#include <stdexcept>
#include <string_view>

#include "core/cost_model.hpp"
#include "experiments/commands.hpp"
#include "gpu/device_info.hpp"
#include "sim/scene.hpp"

namespace brickyard {

std::string GpuScene::volume_source() const { return procedural ? gpu::describe(*procedural) : "file:" + volume_file; }

void add_gpu_scene_options(po::options_description& options) {
  // The simulator's defaults, so that a trace captured with the defaults replays in an experiment that keeps them.
  const SimConfig sim;
  const CameraPathParams& cam = sim.camera;
  const SceneParams& scene = sim.scene;
  // clang-format off
  options.add_options()
      ("volume", po::value<std::string>()->default_value("1024"), "procedural volume size: X (a cube) or X,Y,Z")
      ("voxel-type", po::value<std::string>()->default_value("uint16"), "procedural voxels: uint8, uint16 or float32")
      ("source", po::value<std::string>()->default_value("shells"), "procedural volume: shells or marschner-lobb")
      ("volume-seed", po::value<std::int64_t>()->default_value(1), "seed of the procedural volume's noise")
      ("volume-file", po::value<std::string>(),
       "a volume file instead: NAME_XxYxZ_TYPE.raw, .nhdr or .nrrd (raw encoding)")
      ("brick-size", po::value<std::int64_t>()->default_value(scene.brick_size), "brick edge in voxels")
      ("image", po::value<std::string>()->default_value(std::to_string(scene.image_width) + "," +
                                                        std::to_string(scene.image_height)),
       "image size: N (square) or W,H")
      ("fov", po::value<double>()->default_value(scene.fov_y_deg, number_text(scene.fov_y_deg)), "vertical field of view in degrees")
      ("step", po::value<double>()->default_value(scene.step, number_text(scene.step)), ("ray step in voxels, in " + ray_step_range()).c_str())
      ("tf", po::value<std::string>()->default_value("ct"), "transfer function: ct, ml or ramp")
      ("ert", po::value<double>()->default_value(0.99, "0.99"),
       "early ray termination at this accumulated opacity within a job (1 disables it)")
      ("unroll", po::value<std::int64_t>()->default_value(gpu::kFastestUnroll),
       "samples fetched per loop iteration: 1, 2, 4 or 8 (8: the fastest with early ray termination, 1 without)")
      ("kernel-shape", po::value<std::string>()->default_value(gpu::to_string(gpu::kKernelShapes[0])),
       "pixels per thread block, WxH, with -morton for interleaved thread order (brickyard_gpu_speed lists them)")
      ("ray-order", po::value<std::string>()->default_value(gpu::kFastestRayOrder),
       "rays a warp marches together: tiles (of --kernel-shape), tiles-sync-B (the tiles starting in step through "
       "the planes of texture axis B), line-A (a screen line along texture axis A), "
       "line-A-sync-B (starting in step through B's planes; A, B among x, y, z), line-A-track-B (keeping in step "
       "all along), auto (line-x-sync-z or line-y-sync-z per job) or auto-track; the image is the same. The default "
       "renders bricked frames with early ray termination fastest (H200; gpu/README.md)")
      ("backend", po::value<std::string>()->default_value("auto"), "gpu, cpu (the reference raycaster) or auto")
      ("frames", po::value<std::int64_t>()->default_value(cam.frames), "frames on the camera path")
      ("seed", po::value<std::int64_t>()->default_value(static_cast<std::int64_t>(cam.seed)), "camera path seed")
      ("candidates", po::value<std::int64_t>()->default_value(cam.candidates), "candidate steps per frame")
      ("max-distance", po::value<double>()->default_value(cam.max_distance, number_text(cam.max_distance)),
       "the eye stays within this many volume diagonals of the centre")
      ("max-step", po::value<double>()->default_value(cam.max_step, number_text(cam.max_step)), "largest step, in volume diagonals");
  // clang-format on
}

GpuScene read_gpu_scene(const po::variables_map& vm, const std::string& command) {
  GpuScene s;
  const auto wrap = [&](auto&& f) {
    try {
      return f();
    } catch (const std::invalid_argument& e) {
      throw InputError(command + ": " + e.what());
    }
  };
  if (vm.count("volume-file") != 0) {
    for (const char* given : {"volume", "voxel-type", "source", "volume-seed"}) {
      if (!vm[given].defaulted()) {
        throw InputError(std::string("--") + given +
                         ": expected no procedural volume option with --volume-file (the "
                         "file gives the size and voxel type), got both");
      }
    }
    s.volume_file = vm["volume-file"].as<std::string>();
    s.procedural.reset();
  } else {
    s.volume = parse_volume(vm["volume"].as<std::string>(), "--volume");
    s.voxel_type = wrap([&] { return gpu::parse_voxel_type(vm["voxel-type"].as<std::string>()); });
    s.procedural = gpu::ProceduralSpec{wrap([&] { return gpu::parse_procedural_kind(vm["source"].as<std::string>()); }),
                                       static_cast<std::uint64_t>(option_int(vm, "volume-seed", 0, INT64_MAX))};
  }
  s.brick_size = option_int(vm, "brick-size", 1, 16382);
  const std::string image = vm["image"].as<std::string>();
  const auto image_size = [&](std::string_view text) {
    int v = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || v < 1 || v > 32768) {
      throw InputError("--image: expected N or W,H with integers in [1, 32768], got '" + image + "'");
    }
    return v;
  };
  const auto comma = image.find(',');
  s.image_width = image_size(std::string_view(image).substr(0, comma));
  s.image_height = comma == std::string::npos ? s.image_width : image_size(std::string_view(image).substr(comma + 1));
  s.fov_y_deg = option_number(vm, "fov", 0.0, true);
  if (s.fov_y_deg >= 180) throw InputError("--fov: expected degrees in (0, 180), got " + std::to_string(s.fov_y_deg));
  s.render.step = option_number(vm, "step", kMinRayStep, false);
  if (s.render.step > kMaxRayStep) {
    throw InputError("--step: expected voxels in " + ray_step_range() + ", got " + number_text(s.render.step));
  }
  s.render.ert_opacity = option_number(vm, "ert", 0.0, true);
  if (s.render.ert_opacity > 1) {
    throw InputError("--ert: expected an opacity in (0, 1] (1 disables it), got " + number_text(s.render.ert_opacity));
  }
  s.render.tf = wrap([&] { return gpu::make_transfer_function(vm["tf"].as<std::string>(), s.render.step); });
  s.unroll = static_cast<int>(option_int(vm, "unroll", 1, 8));
  if (s.unroll != 1 && s.unroll != 2 && s.unroll != 4 && s.unroll != 8) {
    throw InputError("--unroll: expected 1, 2, 4 or 8, got " + std::to_string(s.unroll));
  }
  try {
    s.kernel_shape = gpu::parse_kernel_shape(vm["kernel-shape"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--kernel-shape: ") + e.what());
  }
  try {
    s.ray_order = gpu::parse_ray_order(vm["ray-order"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--ray-order: ") + e.what());
  }
  const std::string backend = vm["backend"].as<std::string>();
  if (backend != "gpu" && backend != "cpu" && backend != "auto") {
    throw InputError("--backend: expected gpu, cpu or auto, got '" + backend + "'");
  }
  const gpu::DeviceInfo dev = gpu::query_device();
  if (backend == "gpu" && !dev.available) throw InputError("--backend gpu: no GPU here (" + dev.why_unavailable + ")");
  s.use_gpu = backend == "gpu" || (backend == "auto" && dev.available);
  s.camera.frames = static_cast<int>(option_int(vm, "frames", 1, 10'000'000));
  s.camera.seed = static_cast<std::uint64_t>(option_int(vm, "seed", 0, INT64_MAX));
  s.camera.candidates = static_cast<int>(option_int(vm, "candidates", 1, 1'000'000));
  s.camera.max_distance = option_number(vm, "max-distance", 0.5, true);
  s.camera.max_step = option_number(vm, "max-step", 0.0, true);
  if (!s.procedural) {
    // Only the header (or the name) is needed here; the voxels are read when the raycaster is built.
    const std::string& f = s.volume_file;
    if (f.ends_with(".raw")) {
      const gpu::RawName n = wrap([&] { return gpu::parse_raw_file_name(f); });
      s.volume = n.extent;
      s.voxel_type = n.type;
    } else {
      const gpu::HostVolume v = wrap([&] { return gpu::read_volume(f); });
      s.volume = v.extent;
      s.voxel_type = v.type;
    }
  }
  s.camera.volume = s.volume;
  return s;
}

std::vector<std::string> scene_input_files(const po::variables_map& vm) {
  if (vm.count("volume-file") == 0) return {};
  const std::string file = vm["volume-file"].as<std::string>();
  try {
    return gpu::volume_files(file);
  } catch (const std::invalid_argument&) {
    return {file};  // read_gpu_scene names what is wrong with it
  }
}

SceneRaycaster make_scene_raycaster(const GpuScene& s) {
  const BrickGrid grid(s.volume, s.brick_size);
  SceneRaycaster r;
  if (s.use_gpu && s.procedural) {
    r.gpu = std::make_unique<gpu::Raycaster>(grid, *s.procedural, s.voxel_type);
  } else {
    gpu::HostVolume v;
    try {
      v = s.procedural ? gpu::generate_volume(*s.procedural, s.volume, s.voxel_type) : gpu::read_volume(s.volume_file);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    if (s.use_gpu) {
      r.gpu = std::make_unique<gpu::Raycaster>(grid, v);
    } else {
      r.cpu = std::make_unique<gpu::CpuRaycaster>(v, grid);
    }
  }
  if (r.gpu) {
    r.gpu->set_settings(s.render);
    r.gpu->set_unroll(s.unroll);
    r.gpu->set_kernel_shape(s.kernel_shape);
    r.gpu->set_ray_order(s.ray_order);
  }
  return r;
}

std::string command_line(const std::string& command, int argc, char** argv) {
  std::string out = "brickyard " + command;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    out += a.find_first_of(" \t\"'") == std::string::npos ? " " + a : " '" + a + "'";
  }
  return out;
}

}  // namespace brickyard
