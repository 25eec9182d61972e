#pragma once
// "compare": "fidelity": every point against the point of the same parameters whose costs come from the trace (its
// costs.source "trace"): the relative error of its mean maximum render time, and of its Table 1 ratio (to Standard at
// the same device count, within its own cost rung) against the trace's ratio. Points are matched by their params
// without the keys of `costs`.
#include <vector>

#include "experiments/json_input.hpp"
#include "experiments/runner.hpp"

namespace brickyard {

// The rung a point's costs are: "closed_form", "model 32", "content 32 cell 16/2", "trace".
std::string rung_label(const CostParams& costs);

struct FidelityComparison {
  // Per point (by index; null where the point did not finish or has no reference point): the metrics to add,
  // {"error_vs_reference": e, "table1_ratio_error": r} (r only for variants of Table 1 with a Standard point).
  std::vector<Json> point_metrics;
  // {"reference": "trace", "rungs": [{"rung", "points", "mean_abs_error_vs_reference", "max_abs_error_vs_reference",
  // "job_error_median", "job_error_p95", "table1_ratio_error", "sim_wall_s"}]}: per rung, the means over its points
  // (job errors: of the points' medians and 95th percentiles), the summed wall time.
  Json summary;
};
FidelityComparison compare_fidelity(const std::vector<Point>& points, const std::vector<PointResult>& results);

}  // namespace brickyard
