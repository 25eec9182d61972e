// brickyard calibrate: fit the analytic cost model's α, β, γ to a measured trace.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <thread>

#include "core/trace.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/content_volume.hpp"
#include "gpu/calibration.hpp"
#include "sim/rung_costs.hpp"
#include "sim/scene.hpp"

namespace brickyard {

namespace {

Json error_json(const gpu::ErrorStats& e) {
  return Json{{"median", e.median}, {"p95", e.p95}, {"mean", e.mean}, {"pairs", e.count}};
}

Json coefficients_json(const CostCoefficients& c) {
  return Json{{"alpha_ms_per_sample", c.alpha},
              {"beta_ms_per_ray", c.beta},
              {"gamma_ms_per_job", c.gamma},
              {"delta_ms_per_longest_sample", c.delta}};
}

const char* fit_name(gpu::CalibrationFit f) { return f == gpu::CalibrationFit::relative ? "relative" : "absolute"; }

Json recommended_json(const gpu::Calibration& c) {
  Json j = coefficients_json(c.recommended_coefficients());
  j["fit"] = fit_name(c.recommended);
  return j;
}

}  // namespace

int cmd_calibrate(int argc, char** argv) {
  po::options_description options("options");
  // clang-format off
  options.add_options()
      ("trace", po::value<std::string>()->required(), "the trace to fit")
      ("frames", po::value<std::int64_t>()->default_value(gpu::kDefaultFitFrames), "fit on the first N frames")
      ("heldout", po::value<std::int64_t>()->default_value(gpu::kDefaultHeldoutFrames),
       "report the error on the next M frames too (default: 300, or the frames the trace has left)")
      ("source", po::value<std::string>()->default_value("model"),
       "the cost rung to fit: closed_form (no rays), model (rays counted), content (rays through the trace's "
       "volume and transfer function, with its early ray termination)")
      ("subsample", po::value<std::int64_t>()->default_value(SimConfig{}.costs.subsample),
       "model and content trace one ray per S x S pixels (default: the simulator's)")
      ("cell", po::value<std::int64_t>()->default_value(SimConfig{}.costs.cell),
       "content: the opacity grid's cell edge in voxels")
      ("cell-samples", po::value<std::int64_t>()->default_value(SimConfig{}.costs.cell_samples),
       "content: voxels evaluated per cell edge")
      ("out", po::value<std::string>(), "also write the result as JSON to this file")
      ("force", "overwrite an existing --out")
      ("json", "print the result as one JSON document on stdout");
  // clang-format on
  const CommandSpec spec{
      "calibrate",
      "--trace FILE [--source RUNG] [--frames N] [--heldout M] [--subsample S] [--cell C] "
      "[--cell-samples K] [--out FILE [--force]] [--json]",
      "Fits cost = alpha*samples + beta*rays + gamma + delta*longest of one cost rung (--source: closed_form, "
      "model, content; experiments/README.md) to every (frame, box) "
      "pair of the first N frames of a trace by least squares on the relative error, with "
      "non-negative coefficients, and by least squares on the absolute error; reports the "
      "per-job relative error of both there and on held-out frames, recommends the one with the "
      "smaller held-out median (the costs.model \"fitted\" preset holds it), and how well the "
      "previous frame predicts the next (the paper's Fig. 8)."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, nullptr, argc, argv, vm)) return 0;
  const std::string path = vm["trace"].as<std::string>();
  const std::string out = vm.count("out") != 0 ? vm["out"].as<std::string>() : "";
  if (vm.count("out") != 0) check_out_file("--out", out, vm.count("force") != 0, {path});
  Trace trace;
  try {
    trace = read_trace(path);
  } catch (const TraceError& e) {
    throw InputError(e.what());
  }
  if (trace.frames < 1) throw InputError(path + ": the trace holds no frames to fit to");
  const auto frames = static_cast<int>(option_int(vm, "frames", 1, trace.frames));
  // Unless given, as many held-out frames as the default or as the trace has left after the fit frames.
  const auto heldout = vm["heldout"].defaulted()
                           ? std::min(gpu::kDefaultHeldoutFrames, trace.frames - frames)
                           : static_cast<int>(option_int(vm, "heldout", 0, trace.frames - frames));
  const auto subsample = static_cast<int>(option_int(vm, "subsample", 1, 4096));
  const std::string source = vm["source"].as<std::string>();
  if (source != "closed_form" && source != "model" && source != "content") {
    throw InputError("--source: expected closed_form, model or content, got " + source);
  }
  const auto cell = static_cast<int>(option_int(vm, "cell", 1, 4096));
  const auto cell_samples = static_cast<int>(option_int(vm, "cell-samples", 1, cell));
  const auto start = std::chrono::steady_clock::now();
  RungParams rung;
  rung.kind = source == "closed_form" ? RungKind::closed_form : RungKind::content;
  rung.step = trace.header.step;
  rung.subsample = subsample;
  if (source == "content") {
    std::shared_ptr<const ContentVolume> volume;
    try {
      volume = content_volume(trace.header, trace.header.step);
    } catch (const std::invalid_argument& e) {
      throw InputError(path + ": " + e.what());
    }
    const int threads = static_cast<int>(std::max(1u, std::min(4u, std::thread::hardware_concurrency())));
    rung.grid = std::make_shared<const OpacityGrid>(*volume, cell, cell_samples, trace.header.step, threads);
    rung.stop_depth = termination_depth(volume->ert_opacity);
  }
  const gpu::Calibration c =
      source == "model" ? gpu::calibrate(trace, frames, heldout, subsample)
                        : gpu::calibrate(trace, frames, heldout, subsample,
                                         [&](const Camera& cam, std::span<const Box3> boxes,
                                             std::span<RayStats> stats) { rung_features(rung, cam, boxes, stats); });
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const gpu::PredictionStats p = gpu::previous_frame_prediction(trace);

  std::fprintf(stderr, "brickyard calibrate: %s (%s, %d frames x %zu boxes)\n", path.c_str(), trace.header.gpu.c_str(),
               trace.frames, trace.boxes.size());
  std::fprintf(
      stderr,
      "  %s, fit on frames [0, %d), subsample %d (%.2f s): relative LS  alpha %.4e ms/sample  beta %.4e ms/ray  "
      "gamma %.4e ms/job  delta %.4e ms/longest sample\n",
      source.c_str(), frames, subsample, wall_s, c.relative.alpha, c.relative.beta, c.relative.gamma, c.relative.delta);
  std::fprintf(stderr,
               "    per-job relative error: fit median %.1f%% p95 %.1f%%; held-out [%d, %d) median %.1f%% "
               "p95 %.1f%%\n",
               100 * c.fit_error.median, 100 * c.fit_error.p95, frames, frames + heldout, 100 * c.heldout_error.median,
               100 * c.heldout_error.p95);
  std::fprintf(stderr, "  absolute LS  alpha %.4e ms/sample  beta %.4e ms/ray  gamma %.4e ms/job  delta %.4e\n",
               c.absolute.alpha, c.absolute.beta, c.absolute.gamma, c.absolute.delta);
  std::fprintf(stderr,
               "    per-job relative error: fit median %.1f%% p95 %.1f%%; held-out [%d, %d) median %.1f%% "
               "p95 %.1f%%\n",
               100 * c.absolute_fit_error.median, 100 * c.absolute_fit_error.p95, frames, frames + heldout,
               100 * c.absolute_heldout_error.median, 100 * c.absolute_heldout_error.p95);
  const CostCoefficients& best = c.recommended_coefficients();
  std::fprintf(
      stderr, "  recommended (smaller %s median error): %s LS  alpha %.4e  beta %.4e  gamma %.4e  delta %.4e\n",
      heldout > 0 ? "held-out" : "fit", fit_name(c.recommended), best.alpha, best.beta, best.gamma, best.delta);
  std::fprintf(stderr,
               "  previous frame as the estimate: per job median %.2f%% p95 %.2f%%; frame total median "
               "%.2f%% p95 %.2f%%\n",
               100 * p.per_job.median, 100 * p.per_job.p95, 100 * p.per_frame_total.median,
               100 * p.per_frame_total.p95);
  const Json result{{"trace", path},
                    {"gpu", trace.header.gpu},
                    {"trace_date", trace.header.date},
                    {"fit_frames", frames},
                    {"heldout_frames", heldout},
                    {"source", source},
                    {"subsample", subsample},
                    {"cell", cell},
                    {"cell_samples", cell_samples},
                    {"wall_s", wall_s},
                    {"relative", coefficients_json(c.relative)},
                    {"relative_fit_error", error_json(c.fit_error)},
                    {"relative_heldout_error", error_json(c.heldout_error)},
                    {"absolute", coefficients_json(c.absolute)},
                    {"absolute_fit_error", error_json(c.absolute_fit_error)},
                    {"absolute_heldout_error", error_json(c.absolute_heldout_error)},
                    {"recommended", recommended_json(c)},
                    {"previous_frame_per_job", error_json(p.per_job)},
                    {"previous_frame_total", error_json(p.per_frame_total)}};
  if (vm.count("out") != 0) {
    write_json_out_file("--out", out, vm.count("force") != 0, result);
  }
  if (vm.count("json") != 0) print_json(result);
  return 0;
}

}  // namespace brickyard
