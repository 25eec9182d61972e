#include "core/baseline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace brickyard {

namespace {

constexpr std::array<std::pair<BaselineKind, std::string_view>, 7> kNames{{
    {BaselineKind::none, "none"},
    {BaselineKind::round_robin, "round-robin"},
    {BaselineKind::contiguous, "contiguous"},
    {BaselineKind::random, "random"},
    {BaselineKind::replicated, "replicated"},
    {BaselineKind::lpt, "lpt"},
    {BaselineKind::equalizer, "equalizer"},
}};

void check_capacity(std::span<const int> capacity) {
  if (capacity.empty()) throw std::invalid_argument("baseline: expected at least one device, got none");
  for (std::size_t d = 0; d < capacity.size(); ++d) {
    if (capacity[d] < 0) {
      throw std::invalid_argument("baseline: capacity of device " + std::to_string(d) + ": expected >= 0, got " +
                                  std::to_string(capacity[d]));
    }
  }
}

std::vector<std::int32_t> identity(int n) {
  std::vector<std::int32_t> ids(static_cast<std::size_t>(std::max(n, 0)));
  std::iota(ids.begin(), ids.end(), 0);
  return ids;
}

double speed_of(std::span<const double> speeds, std::size_t d) { return speeds.empty() ? 1.0 : speeds[d]; }

}  // namespace

BaselineKind parse_baseline_kind(std::string_view name) {
  std::string all;
  for (const auto& [kind, text] : kNames) {
    if (text == name) return kind;
    all += (all.empty() ? "" : ", ") + std::string(text);
  }
  throw std::invalid_argument("expected one of " + all + ", got \"" + std::string(name) + "\"");
}

std::string_view to_string(BaselineKind k) {
  for (const auto& [kind, text] : kNames) {
    if (kind == k) return text;
  }
  return "?";
}

std::vector<DeviceId> deal_round_robin(std::span<const std::int32_t> order, std::span<const int> capacity) {
  check_capacity(capacity);
  const std::size_t devices = capacity.size();
  std::vector<DeviceId> owner(order.size(), DeviceId(-1));
  std::vector<int> room(capacity.begin(), capacity.end());
  std::size_t next = 0;  // the device whose turn it is
  for (const std::int32_t b : order) {
    for (std::size_t tried = 0; tried < devices; ++tried) {
      const std::size_t d = (next + tried) % devices;
      if (room[d] == 0) continue;
      --room[d];
      owner[static_cast<std::size_t>(b)] = DeviceId(static_cast<std::int32_t>(d));
      next = (d + 1) % devices;
      break;
    }
  }
  return owner;
}

std::vector<DeviceId> round_robin_owners(int bricks, std::span<const int> capacity) {
  const std::vector<std::int32_t> ids = identity(bricks);
  return deal_round_robin(ids, capacity);
}

std::vector<DeviceId> contiguous_owners(int bricks, std::span<const int> capacity) {
  check_capacity(capacity);
  const auto devices = static_cast<std::int64_t>(capacity.size());
  std::vector<DeviceId> owner(static_cast<std::size_t>(std::max(bricks, 0)), DeviceId(-1));
  std::vector<int> room(capacity.begin(), capacity.end());
  std::int64_t d = 0;
  for (std::int64_t b = 0; b < bricks; ++b) {
    // The device whose share b falls in, or a later one with room when it is full.
    std::int64_t e = std::max(d, b * devices / bricks);
    while (e < devices && room[static_cast<std::size_t>(e)] == 0) ++e;
    if (e == devices) continue;
    --room[static_cast<std::size_t>(e)];
    owner[static_cast<std::size_t>(b)] = DeviceId(static_cast<std::int32_t>(e));
    d = e;
  }
  return owner;
}

std::vector<DeviceId> random_owners(int bricks, std::span<const int> capacity, Rng& rng) {
  std::vector<std::int32_t> order = identity(bricks);
  shuffle(std::span<std::int32_t>(order), rng);
  return deal_round_robin(order, capacity);
}

Distribution distribution_of_owners(std::span<const DeviceId> owner, int devices) {
  Distribution dist;
  dist.bricks_of.resize(static_cast<std::size_t>(devices));
  for (std::size_t b = 0; b < owner.size(); ++b) {
    if (owner[b].value() >= 0) {
      dist.bricks_of[owner[b].index()].push_back(BrickId(static_cast<std::int32_t>(b)));
    }
  }
  return dist;  // bricks ascending: b runs in order
}

std::vector<DeviceId> lpt_owners(std::span<const double> estimate, std::span<const DeviceId> current,
                                 std::span<const int> capacity, std::span<const double> speeds) {
  check_capacity(capacity);
  if (current.size() != estimate.size()) {
    throw std::invalid_argument("lpt: expected one current owner per brick (" + std::to_string(estimate.size()) +
                                "), got " + std::to_string(current.size()));
  }
  if (!speeds.empty() && speeds.size() != capacity.size()) {
    throw std::invalid_argument("lpt: expected one speed per device (" + std::to_string(capacity.size()) + "), got " +
                                std::to_string(speeds.size()));
  }
  std::vector<std::pair<double, std::int32_t>> order;
  order.reserve(estimate.size());
  for (std::size_t b = 0; b < estimate.size(); ++b) order.emplace_back(-estimate[b], static_cast<std::int32_t>(b));
  std::stable_sort(order.begin(), order.end());  // ties by id: b is the second key and the input is in id order

  const std::size_t devices = capacity.size();
  std::vector<double> load(devices, 0.0);
  std::vector<int> room(capacity.begin(), capacity.end());
  std::vector<DeviceId> owner(estimate.size(), DeviceId(-1));
  for (const auto& [neg, b] : order) {
    const double cost = -neg;
    const DeviceId mine = current[static_cast<std::size_t>(b)];
    std::int64_t best = -1;
    double best_load = 0;
    for (std::size_t d = 0; d < devices; ++d) {
      if (room[d] == 0) continue;
      const double after = load[d] + cost / speed_of(speeds, d);
      const bool better =
          best < 0 || after < best_load || (after == best_load && mine.value() == static_cast<std::int32_t>(d));
      if (better) {
        best = static_cast<std::int64_t>(d);
        best_load = after;
      }
    }
    if (best < 0) continue;
    load[static_cast<std::size_t>(best)] = best_load;
    --room[static_cast<std::size_t>(best)];
    owner[static_cast<std::size_t>(b)] = DeviceId(static_cast<std::int32_t>(best));
  }
  return owner;
}

EqualizerWindows equalizer_windows(int bricks, std::span<const int> capacity) {
  check_capacity(capacity);
  const auto devices = static_cast<double>(capacity.size());
  const auto n = static_cast<double>(bricks);
  EqualizerWindows w;
  for (std::size_t d = 0; d < capacity.size(); ++d) {
    const double size = std::min(n, static_cast<double>(capacity[d]));
    const double centre = (static_cast<double>(d) + 0.5) * n / devices;
    const double lo = std::clamp(std::round(centre - size / 2), 0.0, n - size);
    w.lo.push_back(lo);
    w.hi.push_back(lo + size);
  }
  return w;
}

std::vector<double> equalizer_even_bounds(int bricks, int devices) {
  std::vector<double> bounds;
  for (int d = 0; d <= devices; ++d) bounds.push_back(static_cast<double>(bricks) * d / devices);
  return bounds;
}

std::vector<double> equalizer_rebalance(std::span<const double> bounds, std::span<const double> time,
                                        std::span<const double> speeds, const EqualizerWindows& windows,
                                        double damping) {
  const std::size_t devices = time.size();
  if (devices == 0 || bounds.size() != devices + 1 || windows.lo.size() != devices || windows.hi.size() != devices ||
      (!speeds.empty() && speeds.size() != devices)) {
    throw std::invalid_argument("equalizer: expected " + std::to_string(devices + 1) + " bounds and " +
                                std::to_string(devices) + " windows and speeds, got " + std::to_string(bounds.size()) +
                                " bounds");
  }
  if (!(damping >= 0 && damping <= 1)) {
    throw std::invalid_argument("equalizer: damping: expected a number in [0, 1], got " + std::to_string(damping));
  }
  // Work per range (time × speed) and the density over it.
  double total_work = 0, total_length = 0, total_speed = 0;
  std::vector<double> work(devices);
  for (std::size_t d = 0; d < devices; ++d) {
    work[d] = time[d] * speed_of(speeds, d);
    total_work += work[d];
    total_length += bounds[d + 1] - bounds[d];
    total_speed += speed_of(speeds, d);
  }
  const double mean_density = total_length > 0 ? total_work / total_length : 0;
  std::vector<double> density(devices);
  for (std::size_t d = 0; d < devices; ++d) {
    const double length = bounds[d + 1] - bounds[d];
    density[d] = length > 0 ? work[d] / length : mean_density;
  }
  std::vector<double> next(bounds.begin(), bounds.end());
  if (total_work > 0) {
    // Walk the piecewise-constant density to each cut at the cumulative target.
    std::size_t range = 0;
    double before = 0;  // work of the ranges before `range`
    double share = 0;
    for (std::size_t d = 1; d < devices; ++d) {
      share += speed_of(speeds, d - 1);
      const double target = total_work * share / total_speed;
      while (range + 1 < devices && before + work[range] < target) before += work[range++];
      const double ideal = density[range] > 0 ? bounds[range] + (target - before) / density[range] : bounds[range + 1];
      next[d] = damping * bounds[d] + (1 - damping) * std::min(ideal, bounds[range + 1]);
    }
  }
  for (std::size_t d = 1; d < devices; ++d) {
    next[d] = std::clamp(next[d], std::max(windows.lo[d], next[d - 1]), std::max(windows.lo[d], windows.hi[d - 1]));
  }
  next[devices] = bounds[devices];
  return next;
}

std::vector<BrickShare> equalizer_shares(std::span<const double> bounds) {
  std::vector<BrickShare> shares;
  for (std::size_t d = 0; d + 1 < bounds.size(); ++d) {
    const double lo = bounds[d], hi = bounds[d + 1];
    for (auto b = static_cast<std::int64_t>(std::floor(lo)); static_cast<double>(b) < hi; ++b) {
      const double overlap = std::min(hi, static_cast<double>(b + 1)) - std::max(lo, static_cast<double>(b));
      if (overlap > 1e-9) {
        shares.push_back({BrickId(static_cast<std::int32_t>(b)), DeviceId(static_cast<std::int32_t>(d)), overlap});
      }
    }
  }
  return shares;
}

Distribution distribution_of_windows(const EqualizerWindows& windows, int bricks) {
  Distribution dist;
  dist.bricks_of.resize(windows.lo.size());
  for (std::size_t d = 0; d < windows.lo.size(); ++d) {
    const auto lo = static_cast<std::int32_t>(std::floor(windows.lo[d]));
    const auto hi = std::min(bricks, static_cast<std::int32_t>(std::ceil(windows.hi[d])));
    for (std::int32_t b = std::max(lo, 0); b < hi; ++b) dist.bricks_of[d].push_back(BrickId(b));
  }
  return dist;
}

}  // namespace brickyard
