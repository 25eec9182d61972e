#include "experiments/table1.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <string>

#include "core/stats.hpp"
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

Table1Cells table1_paper_cells() {
  Table1Cells cells{};
  const auto& paper = table1_paper();
  for (std::size_t r = 0; r < paper.size(); ++r) cells[r] = {paper[r].paper_ms_8, paper[r].paper_ms_4};
  return cells;
}

namespace {
// Rows of table1_paper(): 0 Standard, 1 Brick Cluster, 2 No Redundancy, 3 BC & NR, 4 No Job Split, 5 BC & NJS.
double ratio(const Table1Cells& c, std::size_t row, std::size_t col) { return c[row][col] / c[0][col]; }
}  // namespace

const std::vector<Table1Finding>& table1_findings() {
  static const std::vector<Table1Finding> findings{
      {"standard_best_8", "at 8 devices Standard is the fastest variant (others >= 0.98 x Standard)",
       [](const Table1Cells& c) {
         double least = ratio(c, 1, 0);
         for (std::size_t r = 2; r < c.size(); ++r) least = std::min(least, ratio(c, r, 0));
         return least;
       },
       0.98, true},
      {"no_redundancy_slower_8", "at 8 devices No Redundancy is >= 15% slower than Standard",
       [](const Table1Cells& c) { return ratio(c, 2, 0); }, 1.15, true},
      {"no_split_slower_8", "at 8 devices No Job Split is >= 15% slower than Standard",
       [](const Table1Cells& c) { return ratio(c, 4, 0); }, 1.15, true},
      {"superlinear_4_to_8", "Standard speeds up >= 2x from 4 to 8 devices",
       [](const Table1Cells& c) { return c[0][1] / c[0][0]; }, 2.0, true},
      {"alike_at_4", "at 4 devices No Redundancy and No Job Split are within 5% of Standard",
       [](const Table1Cells& c) { return std::max(std::fabs(ratio(c, 2, 1) - 1), std::fabs(ratio(c, 4, 1) - 1)); },
       0.05, false},
  };
  return findings;
}

bool finding_holds(const Table1Finding& f, const Table1Cells& cells) {
  const double v = f.statistic(cells);
  return f.at_least ? v >= f.bound : v <= f.bound;  // NaN compares false either way
}

double table1_ratio_error(const Table1Cells& ours, int* compared) {
  const Table1Cells paper = table1_paper_cells();
  double sum = 0;
  int n = 0;
  for (std::size_t r = 1; r < ours.size(); ++r) {
    for (std::size_t col = 0; col < 2; ++col) {
      const double our_ratio = ratio(ours, r, col);
      if (!std::isfinite(our_ratio)) continue;
      sum += std::fabs(our_ratio - ratio(paper, r, col)) / ratio(paper, r, col);
      ++n;
    }
  }
  if (compared != nullptr) *compared = n;
  return n > 0 ? sum / n : kNaN;
}

namespace {

// The comparison over the points in `members` (one regime: the points differ only in variant, device count and
// seeds).
Json compare_group(const std::vector<Point>& points, const std::vector<PointResult>& results,
                   const std::vector<std::size_t>& members) {
  const auto& paper = table1_paper();
  // Per camera-seed index k: sum and count of mean_max_render_ms over the points of each cell. A cell's seeds are
  // those every point of it ran.
  std::size_t seeds = std::numeric_limits<std::size_t>::max();
  std::vector<Table1Cells> sum;
  std::vector<std::array<int, 2>> count(paper.size(), {0, 0});
  for (const std::size_t i : members) {
    if (!results[i].finished) continue;
    const SimConfig& c = points[i].config;
    for (std::size_t r = 0; r < paper.size(); ++r) {
      if (paper[r].variant != c.policy.variant) continue;
      for (std::size_t col = 0; col < kDevices.size(); ++col) {
        if (kDevices[col] != c.cluster.devices) continue;
        const std::vector<const RunResult*> runs = seed_runs(results[i]);
        seeds = std::min(seeds, runs.size());
        if (sum.size() < runs.size()) sum.resize(runs.size(), Table1Cells{});
        for (std::size_t k = 0; k < runs.size(); ++k) sum[k][r][col] += runs[k]->metrics.mean_max_render_ms;
        ++count[r][col];
      }
    }
  }
  if (seeds == std::numeric_limits<std::size_t>::max()) seeds = 0;
  std::vector<Table1Cells> per_seed(seeds);
  Table1Cells mean{};
  for (std::size_t r = 0; r < paper.size(); ++r) {
    for (std::size_t col = 0; col < 2; ++col) {
      mean[r][col] = count[r][col] > 0 && seeds > 0 ? 0.0 : kNaN;
      for (std::size_t k = 0; k < seeds; ++k) {
        per_seed[k][r][col] = count[r][col] > 0 ? sum[k][r][col] / count[r][col] : kNaN;
        mean[r][col] += per_seed[k][r][col] / static_cast<double>(seeds);
      }
    }
  }
  const auto interval = [&](auto&& of) {
    std::vector<double> v;
    for (const Table1Cells& c : per_seed) v.push_back(of(c));
    return mean_interval(v);
  };
  const auto ci_or_null = [&](const MeanInterval& m) {
    return seeds >= 2 && std::isfinite(m.half_width) ? Json(m.half_width) : Json(nullptr);
  };
  Json rows = Json::array();
  for (std::size_t r = 0; r < paper.size(); ++r) {
    for (std::size_t col = 0; col < kDevices.size(); ++col) {
      if (count[r][col] == 0) continue;
      const double paper_ms = col == 0 ? paper[r].paper_ms_8 : paper[r].paper_ms_4;
      const double paper_standard = col == 0 ? paper[0].paper_ms_8 : paper[0].paper_ms_4;
      Json row;
      row["variant"] = std::string(to_string(paper[r].variant));
      row["paper_name"] = paper[r].paper_name;
      row["devices"] = kDevices[col];
      row["points"] = count[r][col];
      row["ours_ms"] = number_or_null(mean[r][col]);
      row["ours_ms_ci95"] = ci_or_null(interval([&](const Table1Cells& c) { return c[r][col]; }));
      row["paper_ms"] = paper_ms;
      row["ours_ratio"] = number_or_null(ratio(mean, r, col));  // NaN without a Standard point at this count
      row["ours_ratio_ci95"] = ci_or_null(interval([&](const Table1Cells& c) { return ratio(c, r, col); }));
      row["paper_ratio"] = paper_ms / paper_standard;
      rows.push_back(std::move(row));
    }
  }
  int compared = 0;
  const double error = table1_ratio_error(mean, &compared);
  Json comparison;
  comparison["table"] = "table1";
  comparison["metric"] = "mean_max_render_ms";
  comparison["rows"] = std::move(rows);
  comparison["mean_relative_error_of_ratios"] = number_or_null(error);
  comparison["cells_compared"] = compared;
  comparison["camera_seeds"] = seeds;
  Json errors = Json::array();
  for (const Table1Cells& c : per_seed) errors.push_back(number_or_null(table1_ratio_error(c)));
  const MeanInterval e = interval([](const Table1Cells& c) { return table1_ratio_error(c); });
  comparison["ratio_error_over_seeds"] = {
      {"mean", number_or_null(seeds > 0 ? e.mean : kNaN)}, {"ci95", ci_or_null(e)}, {"per_seed", errors}};
  Json findings = Json::array();
  int held = 0;
  for (const Table1Finding& f : table1_findings()) {
    int seeds_holding = 0;
    for (const Table1Cells& c : per_seed) seeds_holding += finding_holds(f, c) ? 1 : 0;
    const MeanInterval v = interval(f.statistic);
    const bool holds = finding_holds(f, mean);
    held += holds ? 1 : 0;
    findings.push_back({{"name", f.name},
                        {"text", f.text},
                        {"bound", f.bound},
                        {"at_least", f.at_least},
                        {"paper", f.statistic(table1_paper_cells())},
                        {"ours", number_or_null(f.statistic(mean))},
                        {"ours_ci95", ci_or_null(v)},
                        {"holds", holds},
                        {"seeds_holding", seeds_holding},
                        {"seeds", seeds}});
  }
  comparison["findings"] = std::move(findings);
  comparison["findings_held"] = held;
  return comparison;
}

// Swept keys that do not make another regime: the cell's coordinates and the seeds (averaged).
bool regime_key(const std::string& key) {
  return key != "policy.variant" && key != "cluster.devices" && key != "seed" && key != "camera.seed" &&
         key != "camera.seeds";
}

}  // namespace

Json compare_table1(const std::vector<Point>& points, const std::vector<PointResult>& results) {
  // One group per regime: the points whose swept keys other than the cell's coordinates and the seeds agree.
  std::vector<Json> keys;
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < points.size(); ++i) {
    Json key = Json::object();
    for (const auto& [k, v] : points[i].params.items()) {
      if (regime_key(k)) key[k] = v;
    }
    const auto g = static_cast<std::size_t>(std::find(keys.begin(), keys.end(), key) - keys.begin());
    if (g == keys.size()) {
      keys.push_back(std::move(key));
      members.emplace_back();
    }
    members[g].push_back(i);
  }
  if (keys.size() <= 1)
    return compare_group(points, results, members.empty() ? std::vector<std::size_t>{} : members[0]);
  Json comparison;
  comparison["table"] = "table1";
  comparison["metric"] = "mean_max_render_ms";
  Json groups = Json::array();
  for (std::size_t g = 0; g < keys.size(); ++g) {
    Json group = compare_group(points, results, members[g]);
    group.erase("table");
    group.erase("metric");
    group["params"] = keys[g];
    groups.push_back(std::move(group));
  }
  comparison["groups"] = std::move(groups);
  return comparison;
}

namespace {

// Several regimes: one line each, the findings held on the mean and by how many seeds, and the ratio error.
void print_groups(const Json& comparison, std::ostream& out) {
  std::vector<std::string> headers{"regime"};
  for (const Table1Finding& f : table1_findings()) headers.emplace_back(f.name);
  headers.emplace_back("held");
  headers.emplace_back("ratio error %");
  TextTable table(headers);
  for (const Json& g : comparison["groups"]) {
    std::string regime;
    for (const auto& [k, v] : g["params"].items()) regime += (regime.empty() ? "" : ", ") + k + "=" + describe(v);
    std::vector<std::string> row{regime};
    const int seeds = g["camera_seeds"].get<int>();
    for (const Json& f : g["findings"]) {
      row.push_back(std::string(f["holds"].get<bool>() ? "yes " : "no ") +
                    std::to_string(f["seeds_holding"].get<int>()) + "/" + std::to_string(seeds));
    }
    row.push_back(std::to_string(g["findings_held"].get<int>()) + "/" + std::to_string(g["findings"].size()));
    const Json& e = g["ratio_error_over_seeds"];
    row.push_back(fixed(100 * number_of(e["mean"]), 1) +
                  (e["ci95"].is_number() ? " +- " + fixed(100 * e["ci95"].get<double>(), 1) : std::string()));
    table.add_row(std::move(row));
  }
  out << "Table 1's findings per regime (on the mean over the camera seeds; n/N: seeds that hold it), and the mean\n"
         "relative error of our ratios against the paper's (mean over seeds and its 95% interval):\n";
  table.print(out);
}

}  // namespace

void print_table1(const Json& comparison, std::ostream& out) {
  if (comparison.contains("groups")) {
    print_groups(comparison, out);
    return;
  }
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
  const int seeds = comparison["camera_seeds"].get<int>();
  const auto pm = [](const Json& ci, double scale, int digits) {
    return ci.is_number() ? " +- " + fixed(scale * ci.get<double>(), digits) : std::string();
  };
  out << "mean relative error of our ratios against the paper's: "
      << (std::isfinite(error) ? fixed(100 * error, 1) + "%" : std::string("-")) << " over "
      << comparison["cells_compared"].get<int>() << " cells";
  if (seeds >= 2) {
    const Json& e = comparison["ratio_error_over_seeds"];
    out << "; per camera path " << fixed(100 * number_of(e["mean"]), 1) << "%" << pm(e["ci95"], 100, 1)
        << "% (mean and 95% interval over " << seeds << " seeds)";
  }
  out << "\nThe paper's findings (on the mean over " << seeds << " camera seed" << (seeds == 1 ? "" : "s")
      << "; seeds: how many of them hold it on their own path):\n";
  TextTable findings({"finding", "paper", "ours", "holds", "seeds"});
  for (const Json& f : comparison["findings"]) {
    findings.add_row({f["text"].get<std::string>(), fixed(f["paper"].get<double>(), 3),
                      fixed(number_of(f["ours"]), 3) + pm(f["ours_ci95"], 1, 3), f["holds"].get<bool>() ? "yes" : "no",
                      std::to_string(f["seeds_holding"].get<int>()) + "/" + std::to_string(seeds)});
  }
  findings.print(out);
  out << comparison["findings_held"].get<int>() << " of " << comparison["findings"].size() << " findings hold\n";
}

}  // namespace brickyard
