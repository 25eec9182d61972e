#include "experiments/fidelity.hpp"

#include <cmath>
#include <map>
#include <string>

namespace brickyard {

namespace {

bool is_cost_key(const std::string& key) { return key == "costs" || key.rfind("costs.", 0) == 0; }

// The point's params without its cost keys, and with or without its variant: what matches it with the reference.
std::string match_key(const Json& params, bool with_variant) {
  Json rest = Json::object();
  for (const auto& [k, v] : params.items()) {
    if (is_cost_key(k) || (!with_variant && k == "policy.variant")) continue;
    rest[k] = v;
  }
  return rest.dump();
}

}  // namespace

std::string rung_label(const CostParams& c) {
  switch (c.source) {
    case CostSourceKind::closed_form:
      return "closed_form";
    case CostSourceKind::model:
      return "model " + std::to_string(c.subsample);
    case CostSourceKind::content:
      return "content " + std::to_string(c.subsample) + " cell " + std::to_string(c.cell) + "/" +
             std::to_string(c.cell_samples);
    case CostSourceKind::trace:
      return "trace";
  }
  return "";
}

FidelityComparison compare_fidelity(const std::vector<Point>& points, const std::vector<PointResult>& results) {
  FidelityComparison out;
  out.point_metrics.assign(points.size(), Json());
  // The reference points by their params without costs; every point's Standard counterpart within its rung.
  std::map<std::string, std::size_t> reference;
  std::map<std::pair<std::string, std::string>, std::size_t> standard;  // (rung, params without variant)
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!results[i].finished) continue;
    if (points[i].config.costs.source == CostSourceKind::trace) reference.emplace(match_key(points[i].params, true), i);
    if (points[i].config.policy.variant == PolicyVariant::standard) {
      standard.emplace(std::pair(rung_label(points[i].config.costs), match_key(points[i].params, false)), i);
    }
  }
  const auto mmr = [&](std::size_t i) { return results[i].result.metrics.mean_max_render_ms; };
  struct Rung {
    std::size_t points{0}, ratio_points{0};
    double abs_error{0}, max_abs_error{0}, job_median{0}, job_p95{0}, ratio_error{0}, wall{0};
    std::int64_t job_points{0};
  };
  std::vector<std::string> order;
  std::map<std::string, Rung> rungs;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!results[i].finished) continue;
    const auto ref = reference.find(match_key(points[i].params, true));
    if (ref == reference.end()) continue;
    const std::string label = rung_label(points[i].config.costs);
    if (!rungs.contains(label)) order.push_back(label);
    Rung& r = rungs[label];
    const RunMetrics& m = results[i].result.metrics;
    const double e = (mmr(i) - mmr(ref->second)) / mmr(ref->second);
    Json extra{{"error_vs_reference", e}};
    r.points += 1;
    r.abs_error += std::abs(e);
    r.max_abs_error = std::max(r.max_abs_error, std::abs(e));
    r.wall += m.sim_wall_s;
    if (m.job_errors > 0) {
      r.job_median += m.job_error_median;
      r.job_p95 += m.job_error_p95;
      r.job_points += 1;
    }
    const auto own_std = standard.find(std::pair(label, match_key(points[i].params, false)));
    const auto ref_std = standard.find(std::pair(std::string("trace"), match_key(points[i].params, false)));
    if (points[i].config.policy.variant != PolicyVariant::standard && own_std != standard.end() &&
        ref_std != standard.end()) {
      const double ratio = mmr(i) / mmr(own_std->second);
      const double ref_ratio = mmr(ref->second) / mmr(ref_std->second);
      const double re = std::abs(ratio - ref_ratio) / ref_ratio;
      extra["table1_ratio_error"] = re;
      r.ratio_error += re;
      r.ratio_points += 1;
    }
    out.point_metrics[i] = std::move(extra);
  }
  Json list = Json::array();
  for (const std::string& label : order) {
    const Rung& r = rungs[label];
    const auto n = static_cast<double>(r.points);
    Json j{{"rung", label},
           {"points", r.points},
           {"mean_abs_error_vs_reference", r.abs_error / n},
           {"max_abs_error_vs_reference", r.max_abs_error},
           {"sim_wall_s", r.wall}};
    if (r.job_points > 0) {
      j["job_error_median"] = r.job_median / static_cast<double>(r.job_points);
      j["job_error_p95"] = r.job_p95 / static_cast<double>(r.job_points);
    }
    if (r.ratio_points > 0) j["table1_ratio_error"] = r.ratio_error / static_cast<double>(r.ratio_points);
    list.push_back(std::move(j));
  }
  out.summary = Json{{"reference", "trace"}, {"rungs", std::move(list)}};
  return out;
}

}  // namespace brickyard
