// brickyard trace: measure per-job render costs along the camera path (GPU; or the CPU reference, for tests).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "core/trace.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/gpu_scene_options.hpp"
#include "experiments/progress.hpp"
#include "gpu/device_info.hpp"
#include "gpu/trace_capture.hpp"

namespace brickyard {

int cmd_trace(int argc, char** argv) {
  po::options_description options("options");
  add_gpu_scene_options(options);
  const SplitLimits limits;
  // clang-format off
  options.add_options()
      ("out", po::value<std::string>(), "the trace file to write (with --resume: that file, unless given)")
      ("force", "overwrite an existing --out")
      ("max-depth", po::value<std::int64_t>()->default_value(3), "K: time every box reachable within K splits")
      ("min-edge", po::value<std::int64_t>()->default_value(limits.min_edge),
       "a box is split only if both halves keep at least this many voxels on the split axis")
      ("warmup", po::value<std::int64_t>()->default_value(3), "untimed renders of frame 0 before timing")
      ("time-limit", po::value<double>()->default_value(0.0),
       "stop after this many seconds and keep the frames measured so far (0: no limit)")
      ("resume", po::value<std::string>(),
       "FILE: continue the capture that FILE holds the first frames of (cut off by --time-limit, or a checkpoint of a "
       "lost one), with the same options; the finished trace is the one a capture in one go would have measured")
      ("checkpoint", po::value<double>()->default_value(60.0),
       "every this many seconds of capture, write the frames measured so far to --out (0: after every frame), for "
       "--resume after a lost machine")
      ("encoding", po::value<std::string>()->default_value("float16"),
       "cost encoding: float16 or float32. Not log8: its range is the whole capture's smallest and largest cost, "
       "not known while checkpoints are written, and a resumed capture would round its kept frames twice; convert "
       "the finished trace with brickyard trace-encode")
      ("json", "print a summary as one JSON document on stdout");
  // clang-format on
  const CommandSpec spec{"trace",
                         "--out FILE [--frames N] [--brick-size S] [--max-depth K] [--time-limit S] [--resume FILE] "
                         "[scene options]",
                         "Walks the camera path of Sec. 6 and, in every frame, times every job box the split rule can "
                         "produce within K levels (all tie orders, the whole bricks included) with CUDA events "
                         "after a warm-up, and writes the trace (format: data/README.md)."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, nullptr, argc, argv, vm)) return 0;
  const std::string resume = vm.count("resume") != 0 ? vm["resume"].as<std::string>() : "";
  if (vm.count("out") == 0 && resume.empty()) {
    throw InputError("brickyard trace: expected --out FILE (see brickyard trace --help)");
  }
  const std::string out = vm.count("out") != 0 ? vm["out"].as<std::string>() : resume;
  const std::string encoding = vm["encoding"].as<std::string>();
  if (encoding == "log8") {
    throw InputError(
        "--encoding: expected float16 or float32, got 'log8' (its range is the whole capture's: convert "
        "the finished trace with brickyard trace-encode)");
  }
  if (encoding != "float16" && encoding != "float32") {
    throw InputError("--encoding: expected float16 or float32, got '" + encoding + "'");
  }
  std::error_code ec;
  const bool continues_out =
      !resume.empty() && std::filesystem::weakly_canonical(out, ec) == std::filesystem::weakly_canonical(resume, ec);
  // Before the capture, which can take many minutes: a trace that cannot be written is known now.
  std::vector<std::string> inputs = scene_input_files(vm);
  if (!resume.empty() && !continues_out) inputs.push_back(resume);
  bool replace = vm.count("force") != 0 || continues_out;  // the trace continued is replaced by its continuation
  check_out_file("--out", out, replace, inputs);
  const GpuScene scene = read_gpu_scene(vm, "brickyard trace");

  gpu::CaptureParams params;
  TraceHeader& h = params.header;
  const gpu::DeviceInfo dev = gpu::query_device();
  h.gpu = scene.use_gpu ? dev.name : "cpu reference raycaster (host clock; not GPU times)";
  h.driver = scene.use_gpu ? dev.driver_version : "-";
  h.cuda = scene.use_gpu ? dev.runtime_version : "-";
  h.date = gpu::utc_now();
  h.command = command_line("trace", argc, argv);
  h.volume_source = scene.volume_source();
  h.transfer_function = gpu::describe(scene.render.tf);
  params.warmup_frames = static_cast<int>(option_int(vm, "warmup", 0, 1000));
  params.time_limit_s = option_number(vm, "time-limit", 0.0, false);
  params.checkpoint_s = option_number(vm, "checkpoint", 0.0, false);
  char ert[32];
  std::snprintf(ert, sizeof ert, "%g", scene.render.ert_opacity);
  h.renderer = std::string(scene.use_gpu ? "cuda raycaster" : "cpu reference") + "; voxels " +
               std::string(gpu::to_string(scene.voxel_type)) + "; ert " + ert + "; unroll " +
               std::to_string(scene.unroll) + "; kernel shape " + gpu::to_string(scene.kernel_shape) + "; ray order " +
               gpu::to_string(scene.ray_order) +
               "; jobs timed round robin over bricks, one CUDA event between consecutive jobs, batch held until "
               "queued; warm-up " +
               std::to_string(params.warmup_frames) + " renders of frame 0";
  h.volume = scene.volume;
  h.voxel_bytes = gpu::voxel_bytes(scene.voxel_type);
  h.brick_size = scene.brick_size;
  h.image_width = scene.image_width;
  h.image_height = scene.image_height;
  h.fov_y_deg = scene.fov_y_deg;
  h.step = scene.render.step;
  h.camera = scene.camera;
  h.max_depth = static_cast<int>(option_int(vm, "max-depth", 0, 16));
  h.limits.max_depth = h.max_depth;
  h.limits.min_edge = option_int(vm, "min-edge", 1, 1 << 20);

  const auto start = std::chrono::steady_clock::now();
  double last_report = -1e9;
  // On a terminal a line updated in place; in a log one line every 5 s.
  const bool tty = isatty(STDERR_FILENO) != 0;
  ProgressBar bar(tty);
  int first_frame = 0;  // of this call: after those of the trace it continues
  params.progress = [&](int done, int total) {
    if (tty) {
      bar.update(done, total);
      return;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (done == total || s - last_report >= 5.0) {
      last_report = s;
      std::fprintf(stderr, "brickyard trace: frame %d/%d, %.0f s, about %.0f s left\n", done, total, s,
                   s / (done - first_frame) * (total - done));
    }
  };
  Trace earlier;
  if (!resume.empty()) {
    if (read_trace_summary(resume).encoding == CostEncoding::log8) {
      throw InputError("--resume " + resume +
                       ": expected a capture's float16 or float32 trace, got a log8 one (its kept frames would be "
                       "rounded twice): resume the trace it was encoded from");
    }
    earlier = read_trace(resume);
    TraceHeader now = h;
    now.camera.volume = now.volume;
    if (const auto differs = gpu::resume_mismatch(earlier.header, earlier.frames, now)) {
      throw InputError("--resume " + resume + ": expected a trace this capture continues, got one whose " + *differs);
    }
    if (earlier.frames == h.camera.frames) {
      throw InputError("--resume " + resume + ": expected a capture cut off before its last frame, got one with all " +
                       std::to_string(earlier.frames) + " frames");
    }
    params.resume = &earlier;
    first_frame = earlier.frames;
    std::fprintf(stderr, "brickyard trace: continuing %s after its %d of %d frames\n", resume.c_str(), earlier.frames,
                 h.camera.frames);
  }
  const CostEncoding cost_encoding = encoding == "float16" ? CostEncoding::float16 : CostEncoding::float32;
  const auto save = [&](const Trace& t) {
    write_out_file("--out", out, replace, [&](const std::string& file) { write_trace(file, t, cost_encoding); });
    replace = true;  // this capture's own file from now on
  };
  params.checkpoint = save;
  SceneRaycaster rc = make_scene_raycaster(scene);
  Trace trace;
  if (rc.gpu) {
    gpu::GpuJobTimer timer(*rc.gpu);
    trace = gpu::capture_trace(params, timer);
  } else {
    gpu::CpuJobTimer timer(*rc.cpu, scene.render);
    trace = gpu::capture_trace(params, timer);
  }
  bar.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  save(trace);
  const auto bytes = static_cast<std::int64_t>(std::filesystem::file_size(out));
  double root_sum = 0;
  for (std::int32_t f = 0; f < trace.frames; ++f) {
    for (std::size_t b = 0; b + 1 < trace.brick_offset.size(); ++b) {
      root_sum += trace.cost(f, static_cast<std::size_t>(trace.brick_offset[b]));
    }
  }
  std::fprintf(stderr,
               "brickyard trace: %s: %d frames x %zu boxes (%zu bricks, K = %d), %.2f MB, %.1f s; mean frame of "
               "whole bricks %.3f ms\n",
               out.c_str(), trace.frames, trace.boxes.size(), trace.brick_offset.size() - 1, h.max_depth,
               static_cast<double>(bytes) / 1e6, seconds, root_sum / trace.frames);
  if (vm.count("json") != 0) {
    print_json(Json{{"trace", out},
                    {"frames", trace.frames},
                    {"boxes", trace.boxes.size()},
                    {"bytes", bytes},
                    {"seconds", seconds},
                    {"mean_whole_brick_frame_ms", root_sum / trace.frames},
                    {"gpu", h.gpu}});
  }
  return 0;
}

}  // namespace brickyard
