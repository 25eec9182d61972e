#include "experiments/sweep_table.hpp"

#include <algorithm>
#include <optional>
#include <ostream>

#include "core/number_text.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/results.hpp"

namespace brickyard {

namespace {

std::string costs_text(const CostParams& costs) {
  if (costs.source == CostSourceKind::trace) return "trace " + costs.trace_path;
  const CostModelSpec spec = cost_model_spec(costs.model);
  const CostCoefficients& c = costs.coefficients;
  const bool preset =
      c.alpha == spec.coefficients.alpha && c.beta == spec.coefficients.beta && c.gamma == spec.coefficients.gamma;
  return "model " + std::string(spec.name) + " (" + (preset ? std::string(spec.gpu) : "coefficients changed") +
         ": alpha " + number_text(c.alpha) + " ms/sample, beta " + number_text(c.beta) + " ms/ray, gamma " +
         number_text(c.gamma) + " ms/job)";
}

std::string effects_text(const EffectsParams& effects) {
  std::string out;
  for (const auto& name : effects.enabled()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// Each distinct value once, in point order, joined by " | ".
std::string distinct(const std::vector<Point>& points, std::string (*text)(const Point&)) {
  std::vector<std::string> seen;
  for (const Point& p : points) {
    std::string t = text(p);
    if (std::find(seen.begin(), seen.end(), t) == seen.end()) seen.push_back(std::move(t));
  }
  std::string out;
  for (const auto& t : seen) out += (out.empty() ? "" : " | ") + t;
  return out;
}

std::string value_label(const Json& v) { return v.is_string() ? v.get<std::string>() : describe(v); }

}  // namespace

std::string run_setup_line(const std::vector<Point>& points) {
  return "costs: " + distinct(points, [](const Point& p) { return costs_text(p.config.costs); }) + "; r " +
         distinct(points, [](const Point& p) { return number_text(p.config.policy.r_ms) + " ms"; }) +
         "; effects: " + distinct(points, [](const Point& p) { return effects_text(p.config.effects); });
}

std::string point_setup_text(const Point& point) {
  const CostParams& costs = point.config.costs;
  return (costs.source == CostSourceKind::trace ? "trace " + costs.trace_path
                                                : "model " + std::string(to_string(costs.model))) +
         ", r " + number_text(point.config.policy.r_ms) + " ms";
}

PivotRequest parse_pivot(const std::string& keys, const std::string& metric, const Experiment& experiment) {
  std::vector<std::string> swept;
  for (const auto& axis : experiment.sweep) swept.push_back(axis.key);
  std::string swept_text;
  for (const auto& k : swept) swept_text += (swept_text.empty() ? "" : ", ") + k;
  if (swept_text.empty()) swept_text = "none";
  const auto comma = keys.find(',');
  PivotRequest request;
  if (comma != std::string::npos) {
    request.row_key = keys.substr(0, comma);
    request.column_key = keys.substr(comma + 1);
  }
  const auto is_swept = [&](const std::string& k) { return std::find(swept.begin(), swept.end(), k) != swept.end(); };
  if (comma == std::string::npos || request.column_key.find(',') != std::string::npos ||
      request.row_key == request.column_key || !is_swept(request.row_key) || !is_swept(request.column_key)) {
    throw InputError("--pivot: expected two different swept keys ROWS,COLUMNS (swept: " + swept_text + "), got '" +
                     keys + "'");
  }
  const std::vector<std::string> names = metric_names();
  if (std::find(names.begin(), names.end(), metric) == names.end()) {
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
    throw InputError("--metric: expected one of " + all + ", got '" + metric + "'");
  }
  request.metric = metric;
  return request;
}

bool larger_is_better(const std::string& metric) { return metric == "redundancy"; }

void print_pivot(const Json& summary, const PivotRequest& request, std::ostream& out) {
  std::vector<Json> rows, columns;
  struct Cell {
    double sum{0};
    int count{0};
  };
  std::vector<std::vector<Cell>> cells;
  const auto index_of = [](std::vector<Json>& values, const Json& v) {
    const auto it = std::find(values.begin(), values.end(), v);
    if (it != values.end()) return static_cast<std::size_t>(it - values.begin());
    values.push_back(v);
    return values.size() - 1;
  };
  int shared = 1;
  for (const Json& point : summary["points"]) {
    const Json& params = point["params"];
    if (!params.contains(request.row_key) || !params.contains(request.column_key)) continue;
    const std::size_t r = index_of(rows, params[request.row_key]);
    const std::size_t c = index_of(columns, params[request.column_key]);
    cells.resize(rows.size());
    for (auto& row : cells) row.resize(std::max(row.size(), columns.size()));
    const Json& value = point["metrics"][request.metric];
    if (!value.is_number()) continue;
    Cell& cell = cells[r][c];
    cell.sum += value.get<double>();
    shared = std::max(shared, ++cell.count);
  }
  for (auto& row : cells) row.resize(columns.size());
  const bool larger = larger_is_better(request.metric);
  out << request.metric << " by " << request.row_key << " (rows) and " << request.column_key << " (columns); * the "
      << (larger ? "largest" : "smallest") << " of its row\n";
  std::vector<std::string> headers{request.row_key + " \\ " + request.column_key};
  for (const Json& c : columns) headers.push_back(value_label(c));
  TextTable table(headers);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::optional<std::size_t> best;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const Cell& cell = cells[r][c];
      if (cell.count == 0) continue;
      const double v = cell.sum / cell.count;
      const double b = best ? cells[r][*best].sum / cells[r][*best].count : 0;
      if (!best || (larger ? v > b : v < b)) best = c;  // ties: the first column
    }
    std::vector<std::string> line{value_label(rows[r])};
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const Cell& cell = cells[r][c];
      line.push_back(cell.count == 0 ? "-" : fixed(cell.sum / cell.count, 3) + (best == c ? "*" : " "));
    }
    table.add_row(std::move(line));
  }
  table.print(out);
  if (shared > 1) {
    out << "(other swept keys vary within a cell: each cell is the mean of its points, up to " << shared << ")\n";
  }
}

}  // namespace brickyard
