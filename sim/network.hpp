#pragma once
// The network and compositing models a scene may pick (cluster.network.*), a ladder from cheapest to the reference:
//   off      messages take no time: image transfer and the timing broadcast add nothing, a brick upload costs its
//            constant only.
//   serial   latency + size / bandwidth per message; a node sends its messages one after another, receivers never
//            share (every transfer gets the whole bandwidth).
//   fair     serial senders, and each node's inbound link shared fairly by the transfers into it (the default).
//   simgrid  the same transfers replayed in SimGrid (sim/simgrid/, only in builds that found SimGrid).
// factors = lv08 applies the bandwidth and latency factors of SimGrid's default LV08 model (they model TCP) to
// serial and fair, and selects LV08 for simgrid (none selects SimGrid's fluid CM02 without a TCP window).
// topology: star (one switch of unlimited capacity), backbone (every transfer between nodes also crosses one shared
// link), fat_tree (two levels: leaves of leaf_size nodes, each leaf one uplink to the spine). off, serial and fair
// model the star only.
#include <string_view>

namespace brickyard {

enum class NetworkModel { off, serial, fair, simgrid };
enum class NetworkFactors { none, lv08 };
enum class NetworkTopology { star, backbone, fat_tree };

std::string_view to_string(NetworkModel m);
std::string_view to_string(NetworkFactors f);
std::string_view to_string(NetworkTopology t);

// SimGrid 3.32's LV08 constants (the network/latency-factor, network/bandwidth-factor, network/TCP-gamma and
// network/weight-S it sets): latency × 13.01, bandwidth × 0.97, and one flow's rate at most TCP-gamma / (2 × route
// latency).
inline constexpr double kLv08LatencyFactor = 13.01;
inline constexpr double kLv08BandwidthFactor = 0.97;
inline constexpr double kLv08TcpGammaBytes = 4194304;
inline constexpr double kLv08WeightS = 20537;  // SimGrid only: RTT weight of max-min sharing (ours share equally)

struct NetworkParams {
  double latency_us{50};       // per message (a route's total latency)
  double bandwidth_gbps{1.0};  // per node link, gigabits per second (both directions, full duplex)
  NetworkModel model{NetworkModel::fair};
  NetworkFactors factors{NetworkFactors::none};
  NetworkTopology topology{NetworkTopology::star};
  double backbone_gbps{10};  // backbone: the shared link's capacity (the cluster's bisection)
  int leaf_size{4};          // fat_tree: nodes per leaf switch (the last leaf may hold fewer)
  double uplink_gbps{4};     // fat_tree: each leaf's link to the spine, per direction
};

// The latency and bandwidth the serial and fair models use: with factors = lv08, latency × 13.01 and bandwidth ×
// 0.97; model off keeps the values (nothing reads them).
NetworkParams effective_network(const NetworkParams& n);
// One transfer's rate cap in Gb/s: infinite, or with factors = lv08 TCP-gamma / (2 × latency) (no cap at latency 0).
double flow_cap_gbps(const NetworkParams& n);

// Throws std::invalid_argument naming the key (as validate_config does) for parameters no run can use, and for a
// topology other than star under a model that only knows the star.
void validate_network(const NetworkParams& n);

}  // namespace brickyard
