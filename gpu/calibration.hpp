#pragma once
// Fitting the analytic cost model (core/cost_model.hpp: cost = α·samples + β·rays + γ) to a measured trace, and how
// well the previous frame predicts the next (the paper's Fig. 8).
#include <cstdint>
#include <functional>
#include <span>

#include "core/cost_model.hpp"
#include "core/trace.hpp"

namespace brickyard::gpu {

// Relative errors |predicted − measured| / measured over (frame, box) pairs.
struct ErrorStats {
  double median{0}, p95{0}, mean{0};
  std::int64_t count{0};
};

// `brickyard calibrate`'s defaults, shared with the test that checks the fitted cost-model preset against them
// (sim/cost_presets.hpp). The subsample is the simulator's (CostParams::subsample).
inline constexpr int kDefaultFitFrames = 300;
inline constexpr int kDefaultHeldoutFrames = 300;

enum class CalibrationFit { relative, absolute };

struct Calibration {
  // Minimises the summed squared RELATIVE error (every job counts alike, as the scheduler compares jobs), with
  // α, β, γ ≥ 0 (the best of the non-negative least-squares fits on every subset of the three).
  CostCoefficients relative;
  // Ordinary least squares of the absolute error (dominated by the large jobs), also with α, β, γ ≥ 0.
  CostCoefficients absolute;
  int fit_frames{0}, heldout_frames{0}, subsample{0};
  ErrorStats fit_error, heldout_error;                    // of `relative`
  ErrorStats absolute_fit_error, absolute_heldout_error;  // of `absolute`
  // The fit with the smaller median per-job relative error on the held-out frames (on the fit frames when none are
  // held out; `relative` on a tie): what predicts frames it was not fitted on, the job the simulator gives it.
  CalibrationFit recommended{CalibrationFit::relative};
  [[nodiscard]] const CostCoefficients& recommended_coefficients() const {
    return recommended == CalibrationFit::relative ? relative : absolute;
  }
};

// Fits on frames [0, fit_frames) and reports the error there and on the next heldout_frames frames, with the model's
// rays and samples from trace_boxes(camera of the frame, box, header.step, subsample). The cameras are the trace's
// recorded poses (or the camera path its header describes, when it recorded none). Throws std::invalid_argument for
// fit_frames < 1, more frames than the trace has, or fewer than 3 jobs with a measured cost > 0 to fit to.
Calibration calibrate(const Trace& trace, int fit_frames, int heldout_frames, int subsample);
// The same with the rays and samples of a frame's boxes from `features(camera, boxes, out)`: any cost rung that
// counts rays and samples (sim/rung_costs.hpp). `subsample` is only recorded.
using BoxFeatures = std::function<void(const Camera&, std::span<const Box3>, std::span<RayStats>)>;
Calibration calibrate(const Trace& trace, int fit_frames, int heldout_frames, int subsample,
                      const BoxFeatures& features);

// The previous frame's measured cost of the same box as the estimate of this frame's, over all frames ≥ 1: per job,
// and for the frame's total over the whole bricks.
struct PredictionStats {
  ErrorStats per_job;
  ErrorStats per_frame_total;
};
PredictionStats previous_frame_prediction(const Trace& trace);

}  // namespace brickyard::gpu
