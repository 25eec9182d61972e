// brickyard step-error: the raycaster's own accuracy against its cost, on the CPU reference raycaster: per ray step,
// the PSNR of the frame against a render at a quarter of that step, the samples taken and the render time.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <vector>

#include "core/camera.hpp"
#include "core/number_text.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/gpu_scene_options.hpp"

namespace brickyard {

namespace {

std::vector<double> parse_steps(const std::string& text) {
  std::vector<double> steps;
  std::istringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    // A quarter of the step must itself be a step the raycaster takes.
    if (item.empty() || *end != '\0' || !(v >= 4 * kMinRayStep && v <= kMaxRayStep)) {
      throw InputError("--steps: expected comma-separated ray steps in [" + number_text(4 * kMinRayStep) + ", " +
                       number_text(kMaxRayStep) + "], got '" + text + "'");
    }
    steps.push_back(v);
  }
  if (steps.empty()) throw InputError("--steps: expected at least one step, got none");
  return steps;
}

// PSNR over the premultiplied RGBA channels of every pixel, peak 1; +inf for identical images.
double psnr(const gpu::Image& a, const gpu::Image& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const gpu::Pixel& p = a.pixels[i];
    const gpu::Pixel& q = b.pixels[i];
    for (const double d : {p.r - q.r, p.g - q.g, p.b - q.b, p.a - q.a}) sum += d * d;
  }
  const double mse = sum / (4.0 * static_cast<double>(a.pixels.size()));
  return mse > 0 ? 10 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
}

}  // namespace

int cmd_step_error(int argc, char** argv) {
  po::options_description options("options");
  add_gpu_scene_options(options);
  // clang-format off
  options.add_options()
      ("steps", po::value<std::string>()->default_value("0.25,0.5,1,2,4"), "the ray steps to measure, in voxels")
      ("frame", po::value<std::int64_t>()->default_value(0), "render this frame of the camera path")
      ("out", po::value<std::string>(), "also write the result as JSON to this file (plot/step_error.py reads it)")
      ("force", "overwrite an existing --out")
      ("json", "print the result as one JSON document on stdout");
  // clang-format on
  const CommandSpec spec{
      "step-error", "[--steps S1,S2,...] [--frame N] [scene options] [--out FILE.json [--force]] [--json]",
      "The price of the ray step: renders one frame of the camera path (every brick one job, composited) with the CPU "
      "reference raycaster at each step and at a quarter of it, and reports the PSNR of the first against the second "
      "(premultiplied RGBA, peak 1), the samples taken and the render time of the first. The transfer function's "
      "opacity is corrected for each step. Use small volumes and images: the CPU renders every sample."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, nullptr, argc, argv, vm)) return 0;
  const std::string out = vm.count("out") != 0 ? vm["out"].as<std::string>() : "";
  if (!out.empty()) check_out_file("--out", out, vm.count("force") != 0, scene_input_files(vm));
  if (!vm["step"].defaulted()) throw InputError("--step: expected --steps (step-error measures several), got --step");
  GpuScene scene = read_gpu_scene(vm, "brickyard step-error");
  scene.use_gpu = false;
  const std::vector<double> steps = parse_steps(vm["steps"].as<std::string>());
  const auto frame = option_int(vm, "frame", 0, 10'000'000);
  scene.camera.frames = static_cast<int>(frame + 1);
  const CameraPose pose = camera_path(scene.camera).back();
  Camera cam;
  try {
    cam = make_camera(pose, scene.fov_y_deg, scene.image_width, scene.image_height);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("brickyard step-error: ") + e.what());
  }
  const SceneRaycaster rc = make_scene_raycaster(scene);
  const BrickGrid grid(scene.volume, scene.brick_size);
  const std::vector<gpu::JobSpec> jobs = gpu::brick_jobs(grid);
  const std::string tf_name = scene.render.tf.name;
  const auto render = [&](double step, double& seconds, std::int64_t& samples) {
    gpu::RenderSettings settings = scene.render;
    settings.step = step;
    settings.tf = gpu::make_transfer_function(tf_name, step);
    const auto start = std::chrono::steady_clock::now();
    gpu::Image img = rc.cpu->render_frame(cam, jobs, settings, gpu::Precision::single);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    samples = 0;
    for (const gpu::JobSpec& j : jobs) samples += rc.cpu->count_samples(cam, j, step);
    return img;
  };
  Json rows = Json::array();
  std::fprintf(stderr, "brickyard step-error: %s, %dx%d, frame %lld, CPU reference raycaster (%s, ert %s)\n",
               scene.volume_source().c_str(), scene.image_width, scene.image_height, static_cast<long long>(frame),
               tf_name.c_str(), number_text(scene.render.ert_opacity).c_str());
  std::fprintf(stderr, "  step   PSNR dB   render s   samples (lattice, before termination)\n");
  for (const double step : steps) {
    double seconds = 0, ref_seconds = 0;
    std::int64_t samples = 0, ref_samples = 0;
    const gpu::Image img = render(step, seconds, samples);
    const gpu::Image ref = render(step / 4, ref_seconds, ref_samples);
    const double db = psnr(img, ref);
    std::fprintf(stderr, "  %-6s %8.2f %10.3f   %lld\n", number_text(step).c_str(), db, seconds,
                 static_cast<long long>(samples));
    Json row{{"step", step},
             {"render_s", seconds},
             {"samples", samples},
             {"reference_step", step / 4},
             {"reference_render_s", ref_seconds}};
    row["psnr_db"] = std::isfinite(db) ? Json(db) : Json(nullptr);  // identical images: no finite PSNR
    rows.push_back(std::move(row));
  }
  const Json result{{"volume_source", scene.volume_source()},
                    {"volume", {scene.volume.x, scene.volume.y, scene.volume.z}},
                    {"brick_size", scene.brick_size},
                    {"image", {scene.image_width, scene.image_height}},
                    {"transfer_function", tf_name},
                    {"ert", scene.render.ert_opacity},
                    {"frame", frame},
                    {"eye", {pose.eye.x, pose.eye.y, pose.eye.z}},
                    {"focus", {pose.focus.x, pose.focus.y, pose.focus.z}},
                    {"steps", std::move(rows)}};
  if (!out.empty()) {
    write_json_out_file("--out", out, vm.count("force") != 0, result);
  }
  if (vm.count("json") != 0) print_json(result);
  return 0;
}

}  // namespace brickyard
