#pragma once
// The comparison with the paper's Table 1 (Frey & Ertl 2011: mean over the camera path of the per-frame maximum
// device render time, 8 and 4 devices). The paper's numbers are comparison targets only: they appear in the
// comparison beside ours, never in place of a result.
#include <array>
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

// The paper's one number for another brick size, in the text under Table 1: with 256³ bricks (64) Standard renders
// for 73 ms at 8 devices (against 55.5 ms with 352³). A comparison target, like the rows above.
constexpr double kPaperStandard256Ms8 = 73.0;

// Mean maximum render time per Table 1 cell: [row of table1_paper()][0: 8 devices, 1: 4 devices]; NaN where no
// point ran.
using Table1Cells = std::array<std::array<double, 2>, 6>;
Table1Cells table1_paper_cells();

// The paper's five findings from Table 1 (Sec. 7), each as one statistic of the cells and the bound that decides it:
//   standard_best_8        at 8 devices no variant is faster than 0.98 × Standard: min over the others of ratio ≥ 0.98
//   no_redundancy_slower_8 redundancy pays at 8 devices: No Redundancy / Standard ≥ 1.15 (paper 1.344)
//   no_split_slower_8      job splitting pays at 8 devices: No Job Split / Standard ≥ 1.15 (paper 1.355)
//   superlinear_4_to_8     Standard speeds up at least 2× from 4 to 8 devices (paper 2.21×)
//   alike_at_4             at 4 devices neither matters: |No Redundancy / Standard − 1| and |No Job Split / Standard −
//                          1| both ≤ 0.05 (paper 0.002)
struct Table1Finding {
  const char* name;
  const char* text;
  double (*statistic)(const Table1Cells&);
  double bound;
  bool at_least;  // holds when statistic ≥ bound (else ≤ bound); NaN never holds
};
const std::vector<Table1Finding>& table1_findings();
bool finding_holds(const Table1Finding& f, const Table1Cells& cells);

// Mean relative error of our ratios to Standard against the paper's, over the non-Standard cells both have (NaN
// when none); `compared` gets their number.
double table1_ratio_error(const Table1Cells& ours, int* compared = nullptr);

// Our mean_max_render_ms per (variant, device count ∈ {8, 4}) beside the paper's, as absolute values and as ratios
// to Standard at the same device count, and the mean relative error of our ratios against the paper's over the
// non-Standard cells where both exist; the same per camera seed, and the five findings with how many seeds hold
// each. Points with the same variant and device count (e.g. a swept seed) are averaged, seed by seed.
// {"table":"table1", "metric":…, "rows":[…], "mean_relative_error_of_ratios":x, "cells_compared":n,
//  "camera_seeds":N, "ratio_error_over_seeds":{"mean","ci95","per_seed"}, "findings":[…]}.
Json compare_table1(const std::vector<Point>& points, const std::vector<PointResult>& results);

// Our table beside the paper's, and the findings, for stderr.
void print_table1(const Json& comparison, std::ostream& out);

}  // namespace brickyard
