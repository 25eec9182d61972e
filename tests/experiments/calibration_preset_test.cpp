// The fitted cost-model presets (sim/cost_presets.hpp) are what `brickyard calibrate` recommends for the committed
// traces: `fitted` for the 1024² trace (data/trace-352.bytrace), `fitted-2704` for the 2704² one
// (data/trace-352-2704.bytrace): the fit rerun with the command's defaults gives the preset's coefficients. After a
// trace is recaptured this fails, printing the new fit, until the preset holds it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include "../sim/uneven_model_scene.hpp"
#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/job_tree.hpp"
#include "core/trace.hpp"
#include "gpu/calibration.hpp"
#include "sim/model_trace.hpp"
#include "sim/rung_costs.hpp"
#include "sim/scene.hpp"

namespace brickyard {
namespace {

const Trace& committed_trace() {
  static const Trace trace = read_trace(std::string(BRICKYARD_SOURCE_DIR) + "/data/trace-352.bytrace");
  return trace;
}

const Trace& preset_trace() {
  static const Trace trace = read_trace(std::string(BRICKYARD_SOURCE_DIR) + "/data/trace-352-2704.bytrace");
  return trace;
}

const int kSubsample = SimConfig{}.costs.subsample;  // calibrate's default

const gpu::Calibration& default_calibration() {
  static const gpu::Calibration c =
      gpu::calibrate(committed_trace(), gpu::kDefaultFitFrames, gpu::kDefaultHeldoutFrames, kSubsample);
  return c;
}

bool within_relative(double a, double b, double tolerance) {
  return std::abs(a - b) <= tolerance * std::max(std::abs(a), std::abs(b));
}

void expect_preset_holds_fit(CostModelPreset p, const CostCoefficients& fit) {
  const CostCoefficients& preset = cost_model_spec(p).coefficients;
  const auto hint = [&] {
    char text[200];
    std::snprintf(text, sizeof text, "update %s in sim/cost_presets.hpp to alpha %.4e, beta %.4e, gamma %.4e",
                  std::string(to_string(p)).c_str(), fit.alpha, fit.beta, fit.gamma);
    return std::string(text);
  };
  EXPECT_TRUE(within_relative(preset.alpha, fit.alpha, 1e-3)) << hint();
  EXPECT_TRUE(within_relative(preset.beta, fit.beta, 1e-3)) << hint();
  EXPECT_TRUE(within_relative(preset.gamma, fit.gamma, 1e-3)) << hint();
}

TEST(FittedCostModel, HoldsTheFitCalibrateRecommendsForTheCommittedTrace) {
  expect_preset_holds_fit(CostModelPreset::fitted, default_calibration().recommended_coefficients());
}

TEST(FittedCostModel, Fitted2704HoldsTheFitCalibrateRecommendsForTheTraceInThePapersRegime) {
  const gpu::Calibration c =
      gpu::calibrate(preset_trace(), gpu::kDefaultFitFrames, gpu::kDefaultHeldoutFrames, kSubsample);
  expect_preset_holds_fit(CostModelPreset::fitted_2704, c.recommended_coefficients());
}

TEST(FittedCostModel, DescribesTheGpuTheTraceWasMeasuredOn) {
  EXPECT_EQ(cost_model_spec(CostModelPreset::fitted).gpu, committed_trace().header.gpu);
  EXPECT_EQ(cost_model_spec(CostModelPreset::fitted_2704).gpu, preset_trace().header.gpu);
}

TEST(FittedCostModel, ItsSplitThresholdIsFiftyTimesTheMeasuredJobOverhead) {
  EXPECT_NEAR(cost_model_spec(CostModelPreset::fitted).r_ms, 50 * 4.06e-3, 1e-12);  // 4.06 µs on the H100
  EXPECT_EQ(cost_model_spec(CostModelPreset::fitted_2704).r_ms, cost_model_spec(CostModelPreset::fitted).r_ms);
}

// Median per-job relative error of `c` on frames [first, last) of `t`, computed here from the trace and core's model.
double median_error(const Trace& t, const CostCoefficients& c, int first, int last) {
  const TraceHeader& h = t.header;
  const BrickGrid grid(h.volume, h.brick_size);
  std::vector<Box3> boxes;
  for (const JobBox& b : t.boxes) boxes.push_back(to_world(job_voxels(grid, b)));
  std::vector<CameraPose> poses = t.poses;
  if (poses.empty()) {  // a trace without recorded poses: the path its header describes
    CameraPathParams p = h.camera;
    p.volume = h.volume;
    poses = camera_path(p);
  }
  std::vector<RayStats> stats(boxes.size());
  std::vector<double> errors;
  for (int f = first; f < last; ++f) {
    const Camera cam = make_camera(poses[static_cast<std::size_t>(f)], h.fov_y_deg, h.image_width, h.image_height);
    trace_boxes(cam, boxes, h.step, kSubsample, stats);
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      const double measured = t.cost(f, b);
      if (measured > 0) errors.push_back(std::abs(job_cost(c, stats[b]) - measured) / measured);
    }
  }
  std::sort(errors.begin(), errors.end());
  return errors[errors.size() / 2];
}

TEST(FittedCostModel, EachPresetHoldsOnlyAtTheImageSizeItWasFittedAt) {
  // sim/cost_presets.hpp: on the held-out frames 300–599 each preset is within about 11% per job (median) of its own
  // trace and far off the other's, whose jobs hold 2.7 times the work or a 2.7th of it.
  const int first = gpu::kDefaultFitFrames, last = first + gpu::kDefaultHeldoutFrames;
  const CostCoefficients& at_1024 = cost_model_spec(CostModelPreset::fitted).coefficients;
  const CostCoefficients& at_2704 = cost_model_spec(CostModelPreset::fitted_2704).coefficients;
  const double own_1024 = median_error(committed_trace(), at_1024, first, last);
  const double own_2704 = median_error(preset_trace(), at_2704, first, last);
  const double other_1024 = median_error(committed_trace(), at_2704, first, last);
  const double other_2704 = median_error(preset_trace(), at_1024, first, last);
  std::printf(
      "per-job median error, held out: fitted on 1024² %.4f, on 2704² %.4f; fitted-2704 on 2704² %.4f, on "
      "1024² %.4f\n",
      own_1024, other_2704, own_2704, other_1024);
  EXPECT_LT(own_1024, 0.12);
  EXPECT_LT(own_2704, 0.08);
  EXPECT_GT(other_1024, 0.25);
  EXPECT_GT(other_2704, 0.25);
}

TEST(Calibrate, RecommendsTheFitWithTheSmallerHeldOutMedianError) {
  const gpu::Calibration& c = default_calibration();
  const int first = gpu::kDefaultFitFrames, last = first + gpu::kDefaultHeldoutFrames;
  const double relative = median_error(committed_trace(), c.relative, first, last);
  const double absolute = median_error(committed_trace(), c.absolute, first, last);
  EXPECT_NEAR(c.heldout_error.median, relative, 1e-9);
  EXPECT_NEAR(c.absolute_heldout_error.median, absolute, 1e-9);
  EXPECT_NE(relative, absolute);
  EXPECT_EQ(c.recommended, absolute < relative ? gpu::CalibrationFit::absolute : gpu::CalibrationFit::relative);
  const CostCoefficients& recommended = c.recommended_coefficients();
  const CostCoefficients& chosen = absolute < relative ? c.absolute : c.relative;
  EXPECT_EQ(recommended.alpha, chosen.alpha);
  EXPECT_EQ(recommended.beta, chosen.beta);
  EXPECT_EQ(recommended.gamma, chosen.gamma);
}

TEST(Calibrate, WithoutHeldOutFramesRecommendsTheFitWithTheSmallerMedianErrorOnTheFitFrames) {
  const gpu::Calibration c = gpu::calibrate(committed_trace(), gpu::kDefaultFitFrames, 0, kSubsample);
  const double relative = median_error(committed_trace(), c.relative, 0, gpu::kDefaultFitFrames);
  const double absolute = median_error(committed_trace(), c.absolute, 0, gpu::kDefaultFitFrames);
  EXPECT_NE(relative, absolute);
  EXPECT_EQ(c.recommended, absolute < relative ? gpu::CalibrationFit::absolute : gpu::CalibrationFit::relative);
}

// An independent check of the fit itself: a trace whose costs are the model's own (sim's model_trace, with known
// coefficients, rounded to float) is fitted back to those coefficients, by both fits, with a relative error on every
// job of float rounding, on the fit frames and the held-out ones.
TEST(Calibrate, FitsBackTheCoefficientsOfATraceMadeByTheModel) {
  const ModelTraceParams p = uneven_model_params(24, 2, {1e-3, 2e-2, 0.5}, 10);
  const Trace t = model_trace(p);
  const gpu::Calibration c = gpu::calibrate(t, 6, 4, p.subsample);
  for (const CostCoefficients& k : {c.relative, c.absolute}) {
    EXPECT_TRUE(within_relative(k.alpha, 1e-3, 1e-5)) << k.alpha;
    EXPECT_TRUE(within_relative(k.beta, 2e-2, 1e-5)) << k.beta;
    EXPECT_TRUE(within_relative(k.gamma, 0.5, 1e-5)) << k.gamma;
  }
  for (const gpu::ErrorStats& e : {c.fit_error, c.heldout_error, c.absolute_fit_error, c.absolute_heldout_error}) {
    EXPECT_GT(e.count, 0);
    EXPECT_LT(e.p95, 1e-6);
  }
}

}  // namespace
}  // namespace brickyard

namespace brickyard {
namespace {

// The closed-form coefficients that experiment files hold are what `brickyard calibrate --source closed_form`
// recommends for the trace each names (the other rungs take seconds to minutes to fit: experiments/README.md lists
// their commands): fidelity.json's rung and table1-h100-paths.json for the 1024² trace, fidelity-2704.json's rung and
// table1-2704-paths.json for the 2704² one, table1-256-2704-paths.json for the 256³ trace at 2704².
CostCoefficients closed_form_fit(const Trace& trace) {
  RungParams rung;
  rung.kind = RungKind::closed_form;
  rung.step = trace.header.step;
  return gpu::calibrate(trace, gpu::kDefaultFitFrames, gpu::kDefaultHeldoutFrames, kSubsample,
                        [&](const Camera& cam, std::span<const Box3> boxes, std::span<RayStats> out) {
                          rung_features(rung, cam, boxes, out);
                        })
      .recommended_coefficients();
}

// The closed-form costs of experiments/FILE: its costs, or the closed-form entry of its costs sweep.
nlohmann::json closed_form_costs(const std::string& file) {
  std::ifstream in(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/" + file);
  const nlohmann::json doc = nlohmann::json::parse(in);
  if (doc.contains("costs") && doc["costs"].value("source", "") == "closed_form") return doc["costs"];
  for (const auto& r : doc["sweep"]["costs"]) {
    if (r["source"] == "closed_form") return r;
  }
  ADD_FAILURE() << file << ": no closed-form costs";
  return nlohmann::json::object({{"alpha", 0}, {"beta", 0}, {"gamma", 0}, {"delta", 0}});
}

void expect_holds_fit(const std::string& file, const CostCoefficients& fit) {
  const nlohmann::json closed = closed_form_costs(file);
  char hint[240];
  std::snprintf(hint, sizeof hint, "update experiments/%s to alpha %.4e, beta %.4e, gamma %.4e, delta %.4e",
                file.c_str(), fit.alpha, fit.beta, fit.gamma, fit.delta);
  // The files round to five significant digits.
  EXPECT_TRUE(within_relative(closed["alpha"].get<double>(), fit.alpha, 1e-4)) << hint;
  EXPECT_TRUE(within_relative(closed["beta"].get<double>(), fit.beta, 1e-4)) << hint;
  EXPECT_TRUE(within_relative(closed["gamma"].get<double>(), fit.gamma, 1e-4)) << hint;
  EXPECT_TRUE(within_relative(closed["delta"].get<double>(), fit.delta, 1e-4)) << hint;
}

TEST(FidelityExperiment, ItsClosedFormRungHoldsTheFitCalibrateRecommends) {
  const CostCoefficients fit = closed_form_fit(committed_trace());
  expect_holds_fit("fidelity.json", fit);
  expect_holds_fit("table1-h100-paths.json", fit);
}

TEST(FidelityExperiment, InThePapersRegimeItsClosedFormRungHoldsTheFitCalibrateRecommends) {
  const CostCoefficients fit = closed_form_fit(preset_trace());
  expect_holds_fit("fidelity-2704.json", fit);
  expect_holds_fit("table1-2704-paths.json", fit);
}

TEST(FidelityExperiment, The256PathsFileHoldsTheClosedFormCalibrateRecommendsForItsTrace) {
  const Trace trace = read_trace(std::string(BRICKYARD_SOURCE_DIR) + "/data/trace-256-2704.bytrace");
  expect_holds_fit("table1-256-2704-paths.json", closed_form_fit(trace));
}

}  // namespace
}  // namespace brickyard
