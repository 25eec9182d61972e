// brickyard render-frame: one composited frame of the camera path (or of a given camera) as a PNG.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/camera.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/gpu_scene_options.hpp"
#include "gpu/parallel.hpp"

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

// The CPU reference's time per ray sample, and per voxel for generating the procedural volume and extracting its
// bricks, on one core, for the estimate before a long render. Measured as CPU time (2026-12-20, the 2-core development
// machine under a load of about 18): `brickyard render-frame --backend cpu --volume 256 --brick-size 128 --image N`
// took 7.01 s at N = 8 (16.8 M voxels, 9618 samples: 418 ns per voxel) and 10.90 s at N = 768 (88.2 M samples: 44 ns
// per sample more).
constexpr double kCpuNsPerSample = 44.0;
constexpr double kCpuNsPerVoxel = 418.0;

std::string seconds_text(double s) {
  char text[32];
  if (s < 120) {
    std::snprintf(text, sizeof text, "%.0f s", s);
  } else {
    std::snprintf(text, sizeof text, "%.1f min", s / 60);
  }
  return text;
}

void check_png_name(const std::string& out) {
  std::string ext = std::filesystem::path(out).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".png") {
    throw InputError("--out: expected a file name ending in .png (render-frame writes PNG), got '" + out + "'");
  }
}

// Ray samples of every job: what the CPU reference's render time is proportional to.
std::int64_t frame_samples(const Camera& cam, const std::vector<gpu::JobSpec>& jobs, double step, int threads) {
  std::vector<std::int64_t> samples(jobs.size());
  gpu::parallel_for(static_cast<std::int64_t>(jobs.size()), threads, [&](std::int64_t j) {
    samples[static_cast<std::size_t>(j)] = gpu::count_job_samples(cam, jobs[static_cast<std::size_t>(j)], step);
  });
  std::int64_t total = 0;
  for (const std::int64_t n : samples) total += n;
  return total;
}

}  // namespace

int cmd_render_frame(int argc, char** argv) {
  po::options_description options("options");
  add_gpu_scene_options(options);
  // clang-format off
  options.add_options()
      ("out", po::value<std::string>()->required(), "the PNG file to write (its name must end in .png)")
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
                         "a PNG: on the GPU when there is one, else with the CPU reference raycaster on all cores "
                         "(progress and an estimate of its time on stderr)."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, nullptr, argc, argv, vm)) return 0;
  const std::string out = vm["out"].as<std::string>();
  check_out_file("--out", out, vm.count("force") != 0, scene_input_files(vm));
  check_png_name(out);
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
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const int threads = gpu::hardware_threads();
  const BrickGrid grid(scene.volume, scene.brick_size);
  const std::vector<gpu::JobSpec> jobs = gpu::brick_jobs(grid);
  std::int64_t samples = 0;
  double make = 0, estimate = 0;
  if (!scene.use_gpu) {
    samples = frame_samples(cam, jobs, scene.render.step, threads);
    make = scene.procedural ? static_cast<double>(scene.volume.volume()) * kCpuNsPerVoxel * 1e-9 / threads : 0;
    estimate = make + static_cast<double>(samples) * kCpuNsPerSample * 1e-9 / threads;
  }
  // What it will take, and a warning when that is long: before making a procedural volume, after reading a file (whose
  // error, if any, stays the only line).
  const auto announce = [&] {
    std::cerr << "brickyard render-frame: cpu reference on " << threads << " threads: " << jobs.size() << " bricks, "
              << number_text(static_cast<double>(samples)) << " ray samples, about " << seconds_text(estimate)
              << std::endl;
    if (estimate > 60) {
      std::cerr << "brickyard render-frame: warning: this frame takes about " << seconds_text(estimate) << " on "
                << threads << " CPU threads (" << seconds_text(make) << " of it making the volume); a smaller "
                << "--volume or --image, or a GPU (--backend gpu), is much faster" << std::endl;
    }
  };
  if (!scene.use_gpu && scene.procedural) announce();
  SceneRaycaster rc = make_scene_raycaster(scene);
  if (!scene.use_gpu && !scene.procedural) announce();
  gpu::Image img;
  if (rc.gpu) {
    img = rc.gpu->render_frame(cam, jobs);
  } else {
    const bool tty = isatty(STDERR_FILENO) != 0;
    const double render_start = elapsed();
    double last_line = render_start;
    rc.cpu->set_threads(threads);
    gpu::CpuRaycaster::FrameOptions frame_options;
    frame_options.job_done = [&](std::size_t, std::size_t done) {
      const double now = elapsed();
      // Every brick on a terminal; else a line at most every 10 s, and the last one.
      if (!tty && done != jobs.size() && now - last_line < 10) return;
      last_line = now;
      const double left = (now - render_start) * static_cast<double>(jobs.size() - done) / static_cast<double>(done);
      std::cerr << (tty ? "\r" : "") << "brickyard render-frame: " << done << "/" << jobs.size() << " bricks, "
                << seconds_text(now) << ", about " << seconds_text(left) << " left   " << (tty ? "" : "\n")
                << std::flush;
    };
    img = rc.cpu->render_frame(cam, jobs, scene.render, gpu::Precision::single, frame_options);
    if (tty) std::cerr << '\n';
  }
  write_out_file("--out", out, vm.count("force") != 0, [&](const std::string& file) {
    gpu::write_png(file, img, {static_cast<float>(bg.x), static_cast<float>(bg.y), static_cast<float>(bg.z), 1.0f});
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "brickyard render-frame: %s (%dx%d, %zu bricks, %s), %.2f s\n", out.c_str(), img.width,
               img.height, jobs.size(), rc.gpu ? "gpu" : "cpu reference", seconds);
  if (vm.count("json") != 0) {
    Json doc{{"png", out},
             {"eye", {pose.eye.x, pose.eye.y, pose.eye.z}},
             {"focus", {pose.focus.x, pose.focus.y, pose.focus.z}},
             {"backend", rc.gpu ? "gpu" : "cpu"},
             {"seconds", seconds}};
    if (!rc.gpu) {
      doc["threads"] = threads;
      doc["samples"] = samples;
    }
    print_json(doc);
  }
  return 0;
}

}  // namespace brickyard
