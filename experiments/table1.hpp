#pragma once
// The comparison with the paper's Table 1 (Frey & Ertl 2011: mean over the camera path of the per-frame maximum
// device render time, 8 and 4 devices). The paper's numbers are comparison targets only: they appear in the
// comparison beside ours, never in place of a result.
#include <iosfwd>
#include <vector>

#include "experiments/config.hpp"
#include "experiments/json_input.hpp"
#include "experiments/runner.hpp"

namespace brickyard {

struct Table1Entry {
  PolicyVariant variant;
  const char* paper_name;
  double paper_ms_8;  // 8 devices
  double paper_ms_4;  // 4 devices
};

// The paper's rows, in its order.
const std::vector<Table1Entry>& table1_paper();

// Our mean_max_render_ms per (variant, device count ∈ {8, 4}) beside the paper's, as absolute values and as ratios
// to Standard at the same device count, and the mean relative error of our ratios against the paper's over the
// non-Standard cells where both exist. Points with the same variant and device count (e.g. a swept seed) are
// averaged. {"table":"table1", "metric":…, "rows":[…], "mean_relative_error_of_ratios":x, "cells_compared":n}.
Json compare_table1(const std::vector<Point>& points, const std::vector<PointResult>& results);

// Our table beside the paper's, for stderr.
void print_table1(const Json& comparison, std::ostream& out);

}  // namespace brickyard
