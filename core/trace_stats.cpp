#include "core/trace_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace brickyard {

Spread spread_of(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("spread_of: expected at least one value, got none");
  std::sort(values.begin(), values.end());
  const auto rank = [&](double q) {
    // Nearest rank: the smallest value with at least q of the values at or below it.
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
    return values[std::min(values.size() - 1, k == 0 ? 0 : k - 1)];
  };
  double sum = 0;
  for (const double v : values) sum += v;
  return Spread{rank(0.05), rank(0.5), rank(0.95), sum / static_cast<double>(values.size()),
                static_cast<std::int64_t>(values.size())};
}

TraceStats trace_stats(const Trace& trace) {
  if (trace.frames < 1) throw std::invalid_argument("trace_stats: expected a trace with frames, got none");
  const auto bricks = static_cast<std::int32_t>(trace.brick_offset.size()) - 1;
  std::vector<std::size_t> whole(static_cast<std::size_t>(bricks));
  for (std::int32_t b = 0; b < bricks; ++b) {
    const auto first = static_cast<std::size_t>(trace.brick_offset[static_cast<std::size_t>(b)]);
    if (first >= trace.boxes.size() || trace.boxes[first].depth() != 0 || trace.boxes[first].brick != BrickId(b)) {
      throw std::invalid_argument("trace_stats: expected the whole box of brick " + std::to_string(b) +
                                  " in the trace, got none");
    }
    whole[static_cast<std::size_t>(b)] = first;
  }
  // Every (parent, low half, high half) triple the trace holds, found once: a box with a level > 0 on an axis is a
  // half of the box one level up on that axis; the low half (even index) names the triple.
  struct Triple {
    std::size_t parent, low, high;
    int depth;
  };
  std::vector<Triple> triples;
  int deepest = 0;
  for (std::size_t i = 0; i < trace.boxes.size(); ++i) {
    const JobBox& box = trace.boxes[i];
    for (int a = 0; a < 3; ++a) {
      if (box.level[a] == 0 || box.index[a] % 2 != 0) continue;
      JobBox parent = box;
      parent.level[a] = static_cast<std::uint8_t>(box.level[a] - 1);
      parent.index[a] = box.index[a] / 2;
      JobBox high = box;
      high.index[a] = box.index[a] + 1;
      const auto p = trace.find(parent);
      const auto h = trace.find(high);
      if (!p || !h) continue;
      triples.push_back({*p, i, *h, box.depth()});
      deepest = std::max(deepest, box.depth());
    }
  }

  TraceStats s;
  s.frames = trace.frames;
  s.bricks = bricks;
  std::vector<double> cv, cheapest, costliest, share;
  std::vector<std::vector<double>> halves(static_cast<std::size_t>(deepest) + 1);
  double brick_sum = 0;
  for (std::int32_t f = 0; f < trace.frames; ++f) {
    double sum = 0, lo = INFINITY, hi = 0;
    for (const std::size_t i : whole) {
      const double c = trace.cost(f, i);
      sum += c;
      lo = std::min(lo, c);
      hi = std::max(hi, c);
    }
    brick_sum += sum;
    const double mean = sum / bricks;
    double squares = 0;
    for (const std::size_t i : whole) squares += (trace.cost(f, i) - mean) * (trace.cost(f, i) - mean);
    if (mean > 0) {
      cv.push_back(std::sqrt(squares / bricks) / mean);
      cheapest.push_back(lo / mean);
      costliest.push_back(hi / mean);
      share.push_back(hi / sum);
    }
    for (const Triple& t : triples) {
      const double parent = trace.cost(f, t.parent);
      if (parent > 0)
        halves[static_cast<std::size_t>(t.depth)].push_back((trace.cost(f, t.low) + trace.cost(f, t.high)) / parent);
    }
  }
  s.mean_frame_ms = brick_sum / trace.frames;
  s.mean_brick_ms = s.mean_frame_ms / bricks;
  if (!cv.empty()) {
    s.brick_cv = spread_of(std::move(cv));
    s.cheapest_over_mean = spread_of(std::move(cheapest));
    s.costliest_over_mean = spread_of(std::move(costliest));
    s.costliest_share = spread_of(std::move(share));
  }
  for (int d = 1; d <= deepest; ++d) {
    auto& v = halves[static_cast<std::size_t>(d)];
    if (!v.empty()) s.split.push_back({d, spread_of(std::move(v))});
  }
  return s;
}

}  // namespace brickyard
