#pragma once
// The comparison of the network models with the SimGrid reference (compare = "network"): every point against every
// point of model simgrid that agrees with it on all keys but cluster.network.model, .factors and .topology (so each
// of our rungs meets SimGrid's fluid and LV08 models, on each topology the sweep lists).
#include <iosfwd>
#include <vector>

#include "experiments/config.hpp"
#include "experiments/json_input.hpp"
#include "experiments/runner.hpp"

namespace brickyard {

// {"table":"network", "rows":[{"index", "model", "factors", "topology", "mean_frame_ms", "sim_wall_s",
//   "against":[{"index", "factors", "topology", "mean_frame_ms", "sim_wall_s", "relative_error"}]}]};
// relative_error = ours / reference − 1 on mean_frame_ms.
Json compare_network(const std::vector<Point>& points, const std::vector<PointResult>& results);

// The comparison as a table, for stderr.
void print_network_comparison(const Json& comparison, std::ostream& out);

}  // namespace brickyard
