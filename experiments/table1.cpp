#include "experiments/table1.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <string>

#include "experiments/cli.hpp"

namespace brickyard {

namespace {
constexpr std::array<int, 2> kDevices{8, 4};
const double kNaN = std::numeric_limits<double>::quiet_NaN();

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
double number_of(const Json& v) { return v.is_number() ? v.get<double>() : kNaN; }
}  // namespace

const std::vector<Table1Entry>& table1_paper() {
  static const std::vector<Table1Entry> rows{
      {PolicyVariant::standard, "Standard", 55.5, 122.9},
      {PolicyVariant::cluster, "Brick Cluster", 58.6, 140.8},
      {PolicyVariant::no_redundancy, "No Redundancy", 74.6, 122.6},
      {PolicyVariant::cluster_no_redundancy, "Brick Cluster & No Redundancy", 85.2, 141.5},
      {PolicyVariant::no_split, "No Job Split", 75.2, 123.2},
      {PolicyVariant::cluster_no_split, "Brick Cluster & No Job Split", 68.2, 142.2},
  };
  return rows;
}

Json compare_table1(const std::vector<Point>& points, const std::vector<PointResult>& results) {
  const auto& paper = table1_paper();
  // ours[row][column]: sum and count of mean_max_render_ms over the points of that cell.
  std::vector<std::array<double, 2>> sum(paper.size(), {0, 0});
  std::vector<std::array<int, 2>> count(paper.size(), {0, 0});
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!results[i].finished) continue;
    const SimConfig& c = points[i].config;
    for (std::size_t r = 0; r < paper.size(); ++r) {
      if (paper[r].variant != c.policy.variant) continue;
      for (std::size_t col = 0; col < kDevices.size(); ++col) {
        if (kDevices[col] != c.cluster.devices) continue;
        sum[r][col] += results[i].result.metrics.mean_max_render_ms;
        ++count[r][col];
      }
    }
  }
  auto ours = [&](std::size_t r, std::size_t col) { return count[r][col] > 0 ? sum[r][col] / count[r][col] : kNaN; };
  Json rows = Json::array();
  double error_sum = 0;
  int compared = 0;
  for (std::size_t r = 0; r < paper.size(); ++r) {
    for (std::size_t col = 0; col < kDevices.size(); ++col) {
      if (count[r][col] == 0) continue;
      const double paper_ms = col == 0 ? paper[r].paper_ms_8 : paper[r].paper_ms_4;
      const double paper_standard = col == 0 ? paper[0].paper_ms_8 : paper[0].paper_ms_4;
      const double our_ratio = ours(r, col) / ours(0, col);  // NaN without a Standard point at this device count
      const double paper_ratio = paper_ms / paper_standard;
      Json row;
      row["variant"] = std::string(to_string(paper[r].variant));
      row["paper_name"] = paper[r].paper_name;
      row["devices"] = kDevices[col];
      row["points"] = count[r][col];
      row["ours_ms"] = number_or_null(ours(r, col));
      row["paper_ms"] = paper_ms;
      row["ours_ratio"] = number_or_null(our_ratio);
      row["paper_ratio"] = paper_ratio;
      rows.push_back(std::move(row));
      if (r != 0 && std::isfinite(our_ratio)) {
        error_sum += std::fabs(our_ratio - paper_ratio) / paper_ratio;
        ++compared;
      }
    }
  }
  Json comparison;
  comparison["table"] = "table1";
  comparison["metric"] = "mean_max_render_ms";
  comparison["rows"] = std::move(rows);
  comparison["mean_relative_error_of_ratios"] = compared > 0 ? Json(error_sum / compared) : Json(nullptr);
  comparison["cells_compared"] = compared;
  return comparison;
}

void print_table1(const Json& comparison, std::ostream& out) {
  const auto& paper = table1_paper();
  TextTable table(
      {"variant", "ours 8", "paper 8", "ours 4", "paper 4", "ours/Std 8", "paper/Std 8", "ours/Std 4", "paper/Std 4"});
  for (const auto& entry : paper) {
    std::array<double, 2> ms{kNaN, kNaN}, paper_ms{kNaN, kNaN}, ratio{kNaN, kNaN}, paper_ratio{kNaN, kNaN};
    bool any = false;
    for (const auto& row : comparison["rows"]) {
      if (row["variant"] != to_string(entry.variant)) continue;
      const std::size_t col = row["devices"] == 8 ? 0 : 1;
      ms[col] = number_of(row["ours_ms"]);
      paper_ms[col] = number_of(row["paper_ms"]);
      ratio[col] = number_of(row["ours_ratio"]);
      paper_ratio[col] = number_of(row["paper_ratio"]);
      any = true;
    }
    if (!any) continue;
    // Three significant digits at least: a current GPU's times are fractions of a millisecond.
    const auto ours = [](double v) {
      return fixed(
          v, std::isfinite(v) && v > 0 && v < 10 ? std::min(4, 2 - static_cast<int>(std::floor(std::log10(v)))) : 1);
    };
    table.add_row({entry.paper_name, ours(ms[0]), fixed(paper_ms[0], 1), ours(ms[1]), fixed(paper_ms[1], 1),
                   fixed(ratio[0], 3), fixed(paper_ratio[0], 3), fixed(ratio[1], 3), fixed(paper_ratio[1], 3)});
  }
  out << "Table 1: mean over the camera path of the per-frame maximum device render time at 8 and 4 devices, ours\n"
         "beside the paper's (GTX 285), in ms and as the ratio to Standard at the same device count:\n";
  table.print(out);
  const double error = number_of(comparison["mean_relative_error_of_ratios"]);
  out << "mean relative error of our ratios against the paper's: "
      << (std::isfinite(error) ? fixed(100 * error, 1) + "%" : std::string("-")) << " over "
      << comparison["cells_compared"].get<int>() << " cells\n";
}

}  // namespace brickyard
