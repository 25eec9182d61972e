#include "sim/network.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/number_text.hpp"

namespace brickyard {

std::string_view to_string(NetworkModel m) {
  switch (m) {
    case NetworkModel::off:
      return "off";
    case NetworkModel::serial:
      return "serial";
    case NetworkModel::fair:
      return "fair";
    case NetworkModel::simgrid:
      return "simgrid";
  }
  return "?";
}

std::string_view to_string(NetworkFactors f) { return f == NetworkFactors::none ? "none" : "lv08"; }

std::string_view to_string(NetworkTopology t) {
  switch (t) {
    case NetworkTopology::star:
      return "star";
    case NetworkTopology::backbone:
      return "backbone";
    case NetworkTopology::fat_tree:
      return "fat_tree";
  }
  return "?";
}

NetworkParams effective_network(const NetworkParams& n) {
  NetworkParams e = n;
  if (n.factors == NetworkFactors::lv08) {
    e.latency_us = n.latency_us * kLv08LatencyFactor;
    e.bandwidth_gbps = n.bandwidth_gbps * kLv08BandwidthFactor;
  }
  return e;
}

double flow_cap_gbps(const NetworkParams& n) {
  if (n.factors != NetworkFactors::lv08 || n.latency_us <= 0) return std::numeric_limits<double>::infinity();
  return kLv08TcpGammaBytes / (2.0 * n.latency_us * 1e-6) * 8.0 / 1e9;
}

namespace {
void require_number(double v, bool ok, const char* key, const char* expected) {
  if (!(ok && std::isfinite(v)))
    throw std::invalid_argument(std::string(key) + ": expected " + expected + ", got " + number_text(v));
}
}  // namespace

void validate_network(const NetworkParams& n) {
  require_number(n.latency_us, n.latency_us >= 0, "cluster.network.latency_us", ">= 0");
  require_number(n.bandwidth_gbps, n.bandwidth_gbps > 0, "cluster.network.bandwidth_gbps", "> 0");
  require_number(n.backbone_gbps, n.backbone_gbps > 0, "cluster.network.backbone_gbps", "> 0");
  require_number(n.uplink_gbps, n.uplink_gbps > 0, "cluster.network.uplink_gbps", "> 0");
  if (n.leaf_size < 1) {
    throw std::invalid_argument("cluster.network.leaf_size: expected >= 1, got " + std::to_string(n.leaf_size));
  }
  if (n.topology != NetworkTopology::star && n.model != NetworkModel::simgrid) {
    throw std::invalid_argument("cluster.network.topology: expected star for model " + std::string(to_string(n.model)) +
                                " (backbone and fat_tree need model simgrid), got " +
                                std::string(to_string(n.topology)));
  }
}

}  // namespace brickyard
