#pragma once
// What regime a trace puts the paper's mechanisms in: how much the bricks of a frame differ (redundancy and job
// splitting have something to balance only where they do), how large a brick is against the per-job overhead, and
// what splitting a box costs (the paper's r exists because two halves need not be cheaper than their parent).
#include <cstdint>
#include <vector>

#include "core/trace.hpp"

namespace brickyard {

// Order statistics of one quantity over frames or pairs (nearest-rank quantiles of the sorted values).
struct Spread {
  double p5{0}, median{0}, p95{0}, mean{0};
  std::int64_t count{0};
};
// Throws std::invalid_argument for no values.
Spread spread_of(std::vector<double> values);

struct SplitLevelStats {
  int depth{0};  // the halves' depth: 1 for the halves of a whole brick
  // (cost of the low half + cost of the high half) / cost of their parent, over every frame and every split of a
  // parent in the trace into two halves that are both in it (parents of cost 0 are left out): 1 where splitting is
  // free, 2 where each half costs its whole parent.
  Spread halves_over_parent;
};

struct TraceStats {
  std::int32_t frames{0};
  std::int32_t bricks{0};
  double mean_brick_ms{0};  // whole bricks, over frames and bricks
  double mean_frame_ms{0};  // sum of a frame's whole bricks, over frames
  // Per frame, over the whole bricks of the frame:
  Spread brick_cv;                     // standard deviation / mean (population)
  Spread cheapest_over_mean;           // cheapest brick / mean brick
  Spread costliest_over_mean;          // costliest brick / mean brick
  Spread costliest_share;              // costliest brick / frame total
  std::vector<SplitLevelStats> split;  // depth 1 .. the trace's K, where the trace has such pairs
};

// Throws std::invalid_argument for a trace without frames or without the whole-brick box of some brick.
TraceStats trace_stats(const Trace& trace);

}  // namespace brickyard
