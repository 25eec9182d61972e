#pragma once
// What `brickyard run` prints about a sweep besides its table of points: one line naming the cost model, r and the
// effects the points run with, and --pivot's grid of one metric over two swept keys with the best cell of each row
// marked.
#include <iosfwd>
#include <string>
#include <vector>

#include "experiments/config.hpp"
#include "experiments/json_input.hpp"

namespace brickyard {

// "costs: model fitted (NVIDIA H100 80GB HBM3: alpha 3.3954e-09 ms/sample, beta 0 ms/ray, gamma 0.042554 ms/job);
// r 0.203 ms; effects: render". A part that differs between points lists each value once, in point order.
std::string run_setup_line(const std::vector<Point>& points);

// "model fitted, r 0.203 ms" or "trace FILE, r 0.203 ms": what a point's progress line names.
std::string point_setup_text(const Point& point);

struct PivotRequest {
  std::string row_key;     // its values label the rows
  std::string column_key;  // its values label the columns
  std::string metric;      // a key of a summary point's "metrics"
};

// "--pivot KEY,KEY" and "--metric NAME", checked before any point runs: both keys swept (and different), the metric
// one of metric_names(). InputError "--pivot: expected …, got …" otherwise.
PivotRequest parse_pivot(const std::string& keys, const std::string& metric, const Experiment& experiment);

// Whether a larger value of the metric is the better one (redundancy); for every other metric the smaller.
bool larger_is_better(const std::string& metric);

// The grid of request.metric over the summary's points: one row per value of row_key, one column per value of
// column_key, in the order the values first appear; "*" after the best cell of each row. A cell that several points
// share (another key is swept too) holds their mean, and a line says so; a cell no point reached is "-".
void print_pivot(const Json& summary, const PivotRequest& request, std::ostream& out);

}  // namespace brickyard
