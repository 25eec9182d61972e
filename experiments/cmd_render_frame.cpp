// brickyard render-frame: one composited frame of the camera path (or of a given camera) as a PNG.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/camera.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/gpu_scene_options.hpp"

namespace brickyard {

namespace {

// Three comma-separated finite numbers, "x,y,z".
Vec3 parse_triple(const std::string& text, const std::string& option, const std::string& expected) {
  Vec3 p;
  char c1 = 0, c2 = 0;
  std::istringstream s(text);
  if (!(s >> p.x >> c1 >> p.y >> c2 >> p.z) || c1 != ',' || c2 != ',' || !s.eof() || !std::isfinite(p.x) ||
      !std::isfinite(p.y) || !std::isfinite(p.z)) {
    throw InputError(option + ": expected " + expected + ", got '" + text + "'");
  }
  return p;
}

Vec3 parse_point(const std::string& text, const std::string& option) {
  return parse_triple(text, option, "x,y,z in voxel units");
}

Vec3 parse_colour(const std::string& text, const std::string& option) {
  const std::string expected = "r,g,b with each in [0, 1]";
  const Vec3 c = parse_triple(text, option, expected);
  for (const double v : {c.x, c.y, c.z}) {
    if (v < 0 || v > 1) throw InputError(option + ": expected " + expected + ", got '" + text + "'");
  }
  return c;
}

}  // namespace

int cmd_render_frame(int argc, char** argv) {
  po::options_description options("options");
  add_gpu_scene_options(options);
  // clang-format off
  options.add_options()
      ("out", po::value<std::string>()->required(), "the PNG file to write")
      ("force", "overwrite an existing --out")
      ("frame", po::value<std::int64_t>()->default_value(0), "render this frame of the camera path")
      ("eye", po::value<std::string>(), "x,y,z: the camera position instead of the path's (needs --focus)")
      ("focus", po::value<std::string>(), "x,y,z: the point looked at")
      ("background", po::value<std::string>()->default_value("0,0,0"), "r,g,b in [0, 1] behind the volume")
      ("json", "print a summary as one JSON document on stdout");
  // clang-format on
  const CommandSpec spec{"render-frame",
                         "--out FILE.png [--force] [--frame N | --eye X,Y,Z --focus X,Y,Z] [scene options]",
                         "Renders every brick as one job, composites the sub-images in visibility order and writes "
                         "a PNG: on the GPU when there is one, else with the CPU reference raycaster."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, nullptr, argc, argv, vm)) return 0;
  const std::string out = vm["out"].as<std::string>();
  check_out_file("--out", out, vm.count("force") != 0, scene_input_files(vm));
  GpuScene scene = read_gpu_scene(vm, "brickyard render-frame");
  CameraPose pose;
  if (!vm["frames"].defaulted()) {
    throw InputError("--frames: expected no frame count (render-frame renders one frame: --frame N), got one");
  }
  if (vm.count("eye") != 0 || vm.count("focus") != 0) {
    if (vm.count("eye") == 0 || vm.count("focus") == 0) throw InputError("--eye and --focus: expected both, got one");
    if (!vm["frame"].defaulted()) throw InputError("--frame: expected either --frame or --eye/--focus, got both");
    pose = {parse_point(vm["eye"].as<std::string>(), "--eye"), parse_point(vm["focus"].as<std::string>(), "--focus")};
  } else {
    const auto frame = option_int(vm, "frame", 0, 10'000'000);
    scene.camera.frames = static_cast<int>(frame + 1);
    pose = camera_path(scene.camera).back();
  }
  const Vec3 bg = parse_colour(vm["background"].as<std::string>(), "--background");
  Camera cam;
  try {
    cam = make_camera(pose, scene.fov_y_deg, scene.image_width, scene.image_height);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("brickyard render-frame: ") + e.what());
  }
  const auto start = std::chrono::steady_clock::now();
  SceneRaycaster rc = make_scene_raycaster(scene);
  const BrickGrid grid(scene.volume, scene.brick_size);
  const std::vector<gpu::JobSpec> jobs = gpu::brick_jobs(grid);
  const gpu::Image img =
      rc.gpu ? rc.gpu->render_frame(cam, jobs) : rc.cpu->render_frame(cam, jobs, scene.render, gpu::Precision::single);
  write_out_file("--out", out, vm.count("force") != 0, [&](const std::string& file) {
    gpu::write_png(file, img, {static_cast<float>(bg.x), static_cast<float>(bg.y), static_cast<float>(bg.z), 1.0f});
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "brickyard render-frame: %s (%dx%d, %zu bricks, %s), %.2f s\n", out.c_str(), img.width,
               img.height, jobs.size(), rc.gpu ? "gpu" : "cpu reference", seconds);
  if (vm.count("json") != 0) {
    print_json(Json{{"png", out},
                    {"eye", {pose.eye.x, pose.eye.y, pose.eye.z}},
                    {"focus", {pose.focus.x, pose.focus.y, pose.focus.z}},
                    {"backend", rc.gpu ? "gpu" : "cpu"},
                    {"seconds", seconds}});
  }
  return 0;
}

}  // namespace brickyard
