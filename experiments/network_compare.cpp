#include "experiments/network_compare.hpp"

#include <cstdio>
#include <ostream>
#include <string>

namespace brickyard {

namespace {

// What picks the network model and its topology; every other key must agree between a point and its reference.
bool is_network_rung_key(const std::string& key) {
  for (const char* k : {"model", "factors", "topology", "backbone_gbps", "leaf_size", "uplink_gbps"}) {
    if (key == std::string("cluster.network.") + k) return true;
  }
  return false;
}

// Adds `value` at `key` to `out` as dotted keys (a section's object as its fields), without the rung's keys.
void flatten_into(Json& out, const std::string& key, const Json& value) {
  if (value.is_object()) {
    for (const auto& [child, v] : value.items()) flatten_into(out, key + "." + child, v);
  } else if (!is_network_rung_key(key)) {
    out[key] = value;
  }
}

// The point's swept keys without the rung's.
Json group_of(const Json& params) {
  Json g = Json::object();
  for (const auto& [key, value] : params.items()) flatten_into(g, key, value);
  return g;
}

std::string percent(double e) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.3f%%", 100.0 * e);
  return buf;
}

}  // namespace

Json compare_network(const std::vector<Point>& points, const std::vector<PointResult>& results) {
  Json rows = Json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!results[i].finished) continue;
    const NetworkParams& n = points[i].config.cluster.network;
    const RunMetrics& m = results[i].result.metrics;
    Json row{{"index", i},
             {"model", std::string(to_string(n.model))},
             {"factors", std::string(to_string(n.factors))},
             {"topology", std::string(to_string(n.topology))},
             {"mean_frame_ms", m.mean_frame_ms},
             {"sim_wall_s", m.sim_wall_s}};
    Json against = Json::array();
    const Json group = group_of(points[i].params);
    for (std::size_t r = 0; r < points.size(); ++r) {
      const NetworkParams& rn = points[r].config.cluster.network;
      if (r == i || !results[r].finished || rn.model != NetworkModel::simgrid) continue;
      if (group_of(points[r].params) != group) continue;
      const RunMetrics& rm = results[r].result.metrics;
      against.push_back({{"index", r},
                         {"factors", std::string(to_string(rn.factors))},
                         {"topology", std::string(to_string(rn.topology))},
                         {"mean_frame_ms", rm.mean_frame_ms},
                         {"sim_wall_s", rm.sim_wall_s},
                         {"relative_error", m.mean_frame_ms / rm.mean_frame_ms - 1.0}});
    }
    row["against"] = std::move(against);
    rows.push_back(std::move(row));
  }
  return Json{{"table", "network"}, {"rows", std::move(rows)}};
}

void print_network_comparison(const Json& comparison, std::ostream& out) {
  out << "network models against the SimGrid reference (relative error of the mean frame time)\n";
  for (const Json& row : comparison["rows"]) {
    char head[160];
    std::snprintf(head, sizeof head, "%4zu  %-8s %-5s %-9s %10.3f ms  %8.3f s", row["index"].get<std::size_t>(),
                  row["model"].get<std::string>().c_str(), row["factors"].get<std::string>().c_str(),
                  row["topology"].get<std::string>().c_str(), row["mean_frame_ms"].get<double>(),
                  row["sim_wall_s"].get<double>());
    out << head;
    for (const Json& a : row["against"]) {
      out << "  vs " << a["index"].get<std::size_t>() << " (simgrid " << a["factors"].get<std::string>() << ' '
          << a["topology"].get<std::string>() << "): " << percent(a["relative_error"].get<double>());
    }
    out << '\n';
  }
}

}  // namespace brickyard
