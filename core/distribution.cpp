#include "core/distribution.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace brickyard {

namespace {

constexpr std::array<std::string_view, 4> kVariantNames{"standard", "cluster", "no-redundancy",
                                                        "cluster-no-redundancy"};

std::string brick_text(BrickId b) { return std::to_string(b.value()); }

void check_brick_range(const Distribution& dist, std::int64_t brick_count) {
  for (int d = 0; d < dist.device_count(); ++d) {
    for (BrickId b : dist.bricks_of[d]) {
      if (b.value() < 0 || b.value() >= brick_count) {
        throw std::invalid_argument("distribution: device " + std::to_string(d) + " holds brick " + brick_text(b) +
                                    ", expected a brick id in [0, " + std::to_string(brick_count) + ")");
      }
    }
  }
}

// What optimize_distribution and QualityTracker need: bricks inside the grid, each device's list sorted and free
// of duplicates.
void check_distribution(const Distribution& dist, std::int64_t brick_count) {
  check_brick_range(dist, brick_count);
  for (int d = 0; d < dist.device_count(); ++d) {
    const auto& bricks = dist.bricks_of[d];
    for (std::size_t i = 1; i < bricks.size(); ++i) {
      if (!(bricks[i - 1] < bricks[i])) {
        throw std::invalid_argument("distribution: device " + std::to_string(d) +
                                    ": expected bricks sorted ascending without duplicates, got " +
                                    brick_text(bricks[i - 1]) + " before " + brick_text(bricks[i]));
      }
    }
  }
}

void check_options(const OptimizeOptions& options) {
  if (!std::isfinite(options.rel_tolerance) || options.rel_tolerance < 0) {
    throw std::invalid_argument("optimize rel_tolerance: expected a finite value >= 0, got " +
                                std::to_string(options.rel_tolerance));
  }
  for (const auto& [name, value] :
       {std::pair{"max_work", options.max_work}, std::pair{"max_table_entries", options.max_table_entries},
        std::pair{"max_table_additions", options.max_table_additions}}) {
    if (value < 0)
      throw std::invalid_argument(std::string("optimize ") + name + ": expected >= 0, got " + std::to_string(value));
  }
}

// sqrt(|b0 - b1|) from the squared grid distance; sqrt is correctly rounded everywhere, std::pow is not.
double real_term(std::int64_t squared_distance) { return std::sqrt(std::sqrt(static_cast<double>(squared_distance))); }

// Neumaier's compensated sum.
class CompensatedSum {
 public:
  void add(double x) {
    const double t = sum_ + x;
    compensation_ += std::abs(sum_) >= std::abs(x) ? (sum_ - t) + x : (x - t) + sum_;
    sum_ = t;
  }
  [[nodiscard]] double value() const { return sum_ + compensation_; }

 private:
  double sum_{0}, compensation_{0};
};

// Listing 1 can strand a brick: late in a run, when every device with room left already holds it, it is dropped
// one copy short while those devices go on giving other bricks an extra copy (4 devices of 48 bricks each over 64
// bricks end with copies 2..4 for about one seed in three). Criterion (b) asks for copy counts within one of each
// other, and that is always reachable: while max - min >= 2, some device holds a most-copied brick but not a
// least-copied one (the first has more holders), and handing that slot over brings the counts closer (the sum of
// squared counts falls). Random picks keep it fair; when the round robin came out balanced it changes nothing.
void balance_copies(Distribution& dist, std::vector<std::uint64_t>& holds, std::size_t words, int brick_count,
                    Rng& rng) {
  std::vector<int> copies(static_cast<std::size_t>(brick_count), 0);
  for (const auto& list : dist.bricks_of) {
    for (BrickId b : list) ++copies[b.index()];
  }
  if (copies.empty()) return;
  auto bit = [&](std::size_t d, BrickId b) -> std::uint64_t& { return holds[d * words + b.index() / 64]; };
  auto mask = [](BrickId b) { return std::uint64_t{1} << (b.index() % 64); };
  std::vector<std::size_t> devices(dist.bricks_of.size());
  for (std::size_t d = 0; d < devices.size(); ++d) devices[d] = d;
  std::vector<BrickId> lows, highs;
  while (true) {
    const auto [lo_it, hi_it] = std::minmax_element(copies.begin(), copies.end());
    const int lo_count = *lo_it, hi_count = *hi_it;
    if (hi_count - lo_count <= 1) return;
    lows.clear();
    highs.clear();
    for (int b = 0; b < brick_count; ++b) {
      if (copies[static_cast<std::size_t>(b)] == lo_count) lows.emplace_back(b);
      if (copies[static_cast<std::size_t>(b)] == hi_count) highs.emplace_back(b);
    }
    shuffle(std::span(lows), rng);
    shuffle(std::span(highs), rng);
    shuffle(std::span(devices), rng);
    for (std::size_t i = 0; i < std::min(lows.size(), highs.size()); ++i) {
      const BrickId lo = lows[i], hi = highs[i];
      const auto d = *std::find_if(devices.begin(), devices.end(), [&](std::size_t dev) {
        return (bit(dev, hi) & mask(hi)) != 0 && (bit(dev, lo) & mask(lo)) == 0;
      });
      bit(d, hi) &= ~mask(hi);
      bit(d, lo) |= mask(lo);
      *std::find(dist.bricks_of[d].begin(), dist.bricks_of[d].end(), hi) = lo;
      --copies[hi.index()];
      ++copies[lo.index()];
    }
  }
}

}  // namespace

DistributionVariant parse_distribution_variant(std::string_view name) {
  for (std::size_t i = 0; i < kVariantNames.size(); ++i) {
    if (name == kVariantNames[i]) return static_cast<DistributionVariant>(i);
  }
  std::string valid;
  for (std::string_view n : kVariantNames) valid += (valid.empty() ? "" : ", ") + std::string(n);
  throw std::invalid_argument("distribution variant: expected one of " + valid + ", got '" + std::string(name) + "'");
}

std::string_view to_string(DistributionVariant v) { return kVariantNames.at(static_cast<std::size_t>(v)); }

Distribution initial_distribution(int brick_count, std::span<const int> capacity, bool redundancy, Rng& rng) {
  if (brick_count < 0) throw std::invalid_argument("brick count: expected >= 0, got " + std::to_string(brick_count));
  const std::size_t device_count = capacity.size();
  std::vector<int> room(device_count);  // bricks a device may still take
  std::vector<int> devices;
  for (std::size_t d = 0; d < device_count; ++d) {
    if (capacity[d] < 0) {
      throw std::invalid_argument("capacity of device " + std::to_string(d) + ": expected >= 0, got " +
                                  std::to_string(capacity[d]));
    }
    // A device can hold each brick once, so a capacity above the brick count means "all of them".
    room[d] = std::min(capacity[d], brick_count);
    if (room[d] > 0) devices.push_back(static_cast<int>(d));
  }
  std::vector<BrickId> bricks;
  bricks.reserve(static_cast<std::size_t>(brick_count));
  for (int b = 0; b < brick_count; ++b) bricks.emplace_back(b);

  // holds[d][b] as a bitset; only redundancy can offer a device a brick twice.
  const std::size_t words = (static_cast<std::size_t>(brick_count) + 63) / 64;
  std::vector<std::uint64_t> holds(redundancy ? device_count * words : 0);

  Distribution dist;
  dist.bricks_of.resize(device_count);
  shuffle(std::span(devices), rng);
  shuffle(std::span(bricks), rng);
  std::size_t d = 0, b = 0;
  // Devices that refused the current brick in a row. While it is non-zero no device leaves the list and the list
  // is not reshuffled, so those devices are distinct; when all remaining ones refused, the brick fits nowhere.
  // A success resets it (Listing 1 never clears its marker), and counting refusals rather than remembering a list
  // position survives a device leaving the list (Listing 1's erase shifts the index its marker holds).
  std::size_t refusals = 0;
  while (!devices.empty() && !bricks.empty()) {
    const auto dev = static_cast<std::size_t>(devices[d]);
    const BrickId brick = bricks[b];
    std::uint64_t* word = redundancy ? &holds[dev * words + brick.index() / 64] : nullptr;
    const std::uint64_t bit = std::uint64_t{1} << (brick.index() % 64);
    if (word == nullptr || (*word & bit) == 0) {
      if (word != nullptr) *word |= bit;
      dist.bricks_of[dev].push_back(brick);
      refusals = 0;
      ++b;
      if (--room[dev] == 0) {
        devices.erase(devices.begin() + static_cast<std::ptrdiff_t>(d));  // full: leaves the list, d moves on
      } else {
        ++d;
      }
    } else {
      if (++refusals == devices.size()) {
        bricks.erase(bricks.begin() + static_cast<std::ptrdiff_t>(b));  // every remaining device holds it
        refusals = 0;
      }
      ++d;
    }
    if (d >= devices.size()) {
      d = 0;
      if (refusals == 0) shuffle(std::span(devices), rng);  // not while a brick is pending
    }
    if (b >= bricks.size()) {
      // Without redundancy one pass over the bricks places each once; that is all there is to place.
      if (!redundancy) break;
      b = 0;
      shuffle(std::span(bricks), rng);
    }
  }
  if (redundancy) balance_copies(dist, holds, words, brick_count, rng);
  for (auto& list : dist.bricks_of) std::sort(list.begin(), list.end());
  return dist;
}

double device_quality(const BrickGrid& grid, std::span<const BrickId> bricks) {
  std::vector<BrickCoord> coord;
  coord.reserve(bricks.size());
  for (BrickId b : bricks) {
    if (b.value() < 0 || b.value() >= grid.brick_count()) {
      throw std::invalid_argument("device quality: brick " + brick_text(b) + " is outside the grid of " +
                                  std::to_string(grid.brick_count()) + " bricks");
    }
    coord.push_back(grid.coord(b));
  }
  CompensatedSum sum;
  for (std::size_t i = 0; i < coord.size(); ++i) {
    for (std::size_t j = i + 1; j < coord.size(); ++j) {
      const std::int64_t dx = coord[i].i - coord[j].i, dy = coord[i].j - coord[j].j, dz = coord[i].k - coord[j].k;
      sum.add(real_term(dx * dx + dy * dy + dz * dz));
    }
  }
  return 2 * sum.value();  // each unordered pair is two ordered pairs
}

// ---------------------------------------------------------------------------------------------------------------
// QualityTracker

namespace {

std::int64_t isqrt(std::int64_t v) {
  auto r = static_cast<std::int64_t>(std::sqrt(static_cast<double>(v)));
  while (r * r > v) --r;
  while ((r + 1) * (r + 1) <= v) ++r;
  return r;
}

}  // namespace

QualityTracker::QualityTracker(const BrickGrid& grid, Distribution dist)
    : counts_(grid.counts()), brick_count_(static_cast<std::size_t>(grid.brick_count())), dist_(std::move(dist)) {
  check_distribution(dist_, grid.brick_count());
  coord_.resize(brick_count_);
  for (std::size_t b = 0; b < brick_count_; ++b) {
    const BrickCoord c = grid.coord(BrickId(static_cast<std::int32_t>(b)));
    coord_[b] = {c.i, c.j, c.k};
  }
  for (int axis = 0; axis < 3; ++axis) {
    const std::int64_t span = counts_[axis] - 1;
    max_squared_distance_ += span * span;
  }
  std::size_t largest_device = 1;
  for (const auto& list : dist_.bricks_of) largest_device = std::max(largest_device, list.size());
  const double largest_term = std::max(1.0, real_term(max_squared_distance_));
  // Every A entry is at most largest_device × largest_term; keep it within 2^60 so sums of a few never overflow.
  fraction_bits_ =
      60 - static_cast<int>(std::ceil(std::log2(static_cast<double>(largest_device) * largest_term * (1 + 1e-9))));
  to_real_ = std::ldexp(1.0, -fraction_bits_);

  // The kernel holds s for every offset (|dk|, |dj|, di), di running over the whole x range, so a brick's terms
  // to one grid row of bricks are one contiguous slice: about two A rows of memory, and row updates vectorise.
  const auto gx = static_cast<std::size_t>(counts_[0]), gy = static_cast<std::size_t>(counts_[1]);
  kernel_row_ = 2 * gx - 1;
  kernel_.resize(static_cast<std::size_t>(counts_[2]) * gy * kernel_row_);
  for (std::size_t dk = 0; dk < static_cast<std::size_t>(counts_[2]); ++dk) {
    for (std::size_t dj = 0; dj < gy; ++dj) {
      for (std::size_t t = 0; t < kernel_row_; ++t) {
        const auto di = static_cast<std::int64_t>(t) - static_cast<std::int64_t>(gx - 1);
        const auto s = static_cast<std::int64_t>(dk * dk + dj * dj) + di * di;
        kernel_[(dk * gy + dj) * kernel_row_ + t] = std::llround(std::ldexp(real_term(s), fraction_bits_));
      }
    }
  }
  min_term_ = brick_count_ > 1 ? std::llround(std::ldexp(1.0, fraction_bits_)) : 0;  // s = 1 at distance 1
  max_term_ = std::llround(std::ldexp(real_term(max_squared_distance_), fraction_bits_));

  const std::size_t device_count = dist_.bricks_of.size();
  a_.resize(device_count * brick_count_);
  quality_.assign(device_count, 0.0);
  for (std::size_t d = 0; d < device_count; ++d) {
    fill_row(d);
    recompute_quality(DeviceId(static_cast<std::int32_t>(d)));
  }
  key_of_brick_.resize(brick_count_);
  words_per_row_ = (gx + 63) / 64;
  row_bits_.assign(gy * static_cast<std::size_t>(counts_[2]) * words_per_row_, 0);
}

const std::int64_t* QualityTracker::kernel_slice(std::int32_t dk, std::int32_t dj, std::int32_t i0) const {
  // Entry i of the slice is s from (i0, ., .) to (i, ., .) at row offsets dk, dj.
  const auto row = static_cast<std::size_t>(std::abs(dk)) * static_cast<std::size_t>(counts_[1]) +
                   static_cast<std::size_t>(std::abs(dj));
  return kernel_.data() + row * kernel_row_ + static_cast<std::size_t>(counts_[0] - 1 - i0);
}

std::int64_t QualityTracker::fixed_term(BrickId a, BrickId b) const {
  const auto& p = coord_[a.index()];
  const auto& q = coord_[b.index()];
  return kernel_slice(p[2] - q[2], p[1] - q[1], p[0])[q[0]];
}

double QualityTracker::term(BrickId a, BrickId b) const {
  if (a.value() < 0 || b.value() < 0 || a.index() >= brick_count_ || b.index() >= brick_count_) {
    throw std::invalid_argument("quality term: bricks " + brick_text(a) + ", " + brick_text(b) +
                                " expected inside the grid of " + std::to_string(brick_count_) + " bricks");
  }
  return static_cast<double>(fixed_term(a, b)) * to_real_;
}

double QualityTracker::total_quality() const {
  CompensatedSum sum;
  for (double q : quality_) sum.add(q);
  return sum.value();
}

bool QualityTracker::holds(DeviceId d, BrickId b) const {
  const auto& list = dist_.bricks_of.at(d.index());
  return std::binary_search(list.begin(), list.end(), b);
}

void QualityTracker::recompute_quality(DeviceId d) {
  // q(d) = sum over b in B(d) of A[d][b], summed exactly in two 30-bit halves (entries are below 2^60).
  std::int64_t high = 0, low = 0;
  for (BrickId b : dist_.bricks_of[d.index()]) {
    const std::int64_t v = a(d, b);
    high += v >> 30;
    low += v & ((std::int64_t{1} << 30) - 1);
  }
  quality_[d.index()] = (std::ldexp(static_cast<double>(high), 30) + static_cast<double>(low)) * to_real_;
}

void QualityTracker::fill_row(std::size_t d) {
  // Grid row by grid row, so the slice of A being summed stays in L1 while every brick of d adds to it.
  std::int64_t* row = a_.data() + d * brick_count_;
  const auto gx = static_cast<std::size_t>(counts_[0]);
  const auto& bricks = dist_.bricks_of[d];
  for (std::int32_t k = 0; k < counts_[2]; ++k) {
    for (std::int32_t j = 0; j < counts_[1]; ++j, row += gx) {
      std::fill(row, row + gx, 0);
      for (BrickId b : bricks) {
        const auto& c = coord_[b.index()];
        const std::int64_t* s = kernel_slice(k - c[2], j - c[1], c[0]);
        for (std::size_t i = 0; i < gx; ++i) row[i] += s[i];
      }
    }
  }
}

void QualityTracker::move_rows(std::size_t d0, BrickId b0, std::size_t d1, BrickId b1) {
  std::int64_t* row0 = a_.data() + d0 * brick_count_;
  std::int64_t* row1 = a_.data() + d1 * brick_count_;
  const auto& c0 = coord_[b0.index()];
  const auto& c1 = coord_[b1.index()];
  const auto gx = static_cast<std::size_t>(counts_[0]);
  for (std::int32_t k = 0; k < counts_[2]; ++k) {
    for (std::int32_t j = 0; j < counts_[1]; ++j, row0 += gx, row1 += gx) {
      const std::int64_t* s0 = kernel_slice(k - c0[2], j - c0[1], c0[0]);
      const std::int64_t* s1 = kernel_slice(k - c1[2], j - c1[1], c1[0]);
      for (std::size_t i = 0; i < gx; ++i) {
        const std::int64_t delta = s1[i] - s0[i];
        row0[i] += delta;
        row1[i] -= delta;
      }
    }
  }
}

void QualityTracker::check_swap(DeviceId d0, BrickId b0, DeviceId d1, BrickId b1) const {
  const auto n = static_cast<std::size_t>(device_count());
  if (d0.value() < 0 || d1.value() < 0 || d0.index() >= n || d1.index() >= n || d0 == d1) {
    throw std::invalid_argument("swap: expected two different devices in [0, " + std::to_string(n) + "), got " +
                                std::to_string(d0.value()) + " and " + std::to_string(d1.value()));
  }
  if (!holds(d0, b0) || holds(d1, b0) || !holds(d1, b1) || holds(d0, b1)) {
    throw std::invalid_argument("swap: expected device " + std::to_string(d0.value()) + " to hold brick " +
                                brick_text(b0) + " and not brick " + brick_text(b1) + ", device " +
                                std::to_string(d1.value()) + " the other way round");
  }
}

double QualityTracker::swap_delta(DeviceId d0, BrickId b0, DeviceId d1, BrickId b1) const {
  check_swap(d0, b0, d1, b1);
  const std::int64_t s = fixed_term(b0, b1);
  const std::int64_t half = (a(d0, b1) - s - a(d0, b0)) + (a(d1, b0) - s - a(d1, b1));
  return 2 * static_cast<double>(half) * to_real_;
}

void QualityTracker::swap(DeviceId d0, BrickId b0, DeviceId d1, BrickId b1) {
  check_swap(d0, b0, d1, b1);
  auto replace = [](std::vector<BrickId>& list, BrickId out, BrickId in) {
    list.erase(std::lower_bound(list.begin(), list.end(), out));
    list.insert(std::lower_bound(list.begin(), list.end(), in), in);
  };
  replace(dist_.bricks_of[d0.index()], b0, b1);
  replace(dist_.bricks_of[d1.index()], b1, b0);
  move_rows(d0.index(), b0, d1.index(), b1);
  recompute_quality(d0);
  recompute_quality(d1);
}

std::optional<QualityTracker::Swap> QualityTracker::best_swap(DeviceId d0, DeviceId d1, Objective objective,
                                                              double rel_tolerance, std::int64_t& work) {
  if (!std::isfinite(rel_tolerance) || rel_tolerance < 0) {
    throw std::invalid_argument("best swap rel_tolerance: expected a finite value >= 0, got " +
                                std::to_string(rel_tolerance));
  }
  const auto& list0 = dist_.bricks_of.at(d0.index());
  const auto& list1 = dist_.bricks_of.at(d1.index());
  // With b0 only on d0 and b1 only on d1 (a brick on both cannot move), the half gain of the swap is
  //   sigma·(A[d1][b0] - A[d0][b0]) + sigma·(A[d0][b1] - A[d1][b1]) - 2·sigma·s(b0, b1) = key0 + key1 - 2·sigma·s,
  // sigma = +1 to spread, -1 to cluster.
  const std::int64_t sigma = objective == Objective::spread ? 1 : -1;
  from_d0_.clear();
  from_d1_.clear();
  auto candidate = [&](std::int64_t key, BrickId b) {
    const auto& c = coord_[b.index()];
    return Candidate{key, b.value(), c[0], c[1], c[2]};
  };
  for (std::size_t i = 0, j = 0; i < list0.size() || j < list1.size();) {
    if (j == list1.size() || (i < list0.size() && list0[i] < list1[j])) {
      from_d0_.push_back(candidate(sigma * (a(d1, list0[i]) - a(d0, list0[i])), list0[i]));
      ++i;
    } else if (i == list0.size() || list1[j] < list0[i]) {
      from_d1_.push_back(candidate(sigma * (a(d0, list1[j]) - a(d1, list1[j])), list1[j]));
      ++j;
    } else {
      ++i, ++j;
    }
  }
  work += static_cast<std::int64_t>(list0.size() + list1.size());
  if (from_d0_.empty() || from_d1_.empty()) return std::nullopt;

  const double threshold =
      std::floor(rel_tolerance * (quality_[d0.index()] + quality_[d1.index()]) * std::ldexp(1.0, fraction_bits_ - 1));
  if (threshold >= std::ldexp(1.0, 62)) return std::nullopt;  // beyond any possible gain
  auto by_key = [](const Candidate& x, const Candidate& y) {
    return x.key > y.key || (x.key == y.key && x.brick < y.brick);
  };
  std::sort(from_d0_.begin(), from_d0_.end(), by_key);
  std::int64_t top1 = from_d1_.front().key;
  for (const Candidate& c : from_d1_) top1 = std::max(top1, c.key);

  // -2·sigma·s <= term_bound for distinct bricks, so key0 + key1 + term_bound bounds the half gain; with key0
  // descending the search stops once no remaining b0 can reach the best so far.
  const std::int64_t term_bound = objective == Objective::spread ? -2 * min_term_ : 2 * max_term_;
  std::int64_t best = static_cast<std::int64_t>(threshold);  // a swap must beat it strictly
  // Ties with the best so far stay in play (the smaller brick pair wins); before any is found, only a gain
  // strictly above the threshold counts.
  std::int64_t need = best + 1;
  std::int32_t best0 = -1, best1 = -1;
  std::int64_t steps = 0;  // candidate pairs evaluated and grid rows probed
  auto consider = [&](const Candidate& c0, std::int64_t key1, std::int32_t brick1, std::int64_t s) {
    ++steps;
    const std::int64_t half = c0.key + key1 - 2 * sigma * s;
    if (half > best || (half == best && best0 >= 0 && (c0.brick < best0 || (c0.brick == best0 && brick1 < best1)))) {
      best = need = half;
      best0 = c0.brick;
      best1 = brick1;
    }
  };
  // Every b1, in descending key order, until the keys alone cannot reach `need`.
  bool sorted1 = false;
  auto scan = [&](const Candidate& c0) {
    if (!sorted1) std::sort(from_d1_.begin(), from_d1_.end(), by_key), sorted1 = true;
    for (const Candidate& c1 : from_d1_) {
      if (c0.key + c1.key + term_bound < need) break;
      consider(c0, c1.key, c1.brick, kernel_slice(c0.z - c1.z, c0.y - c1.y, c0.x)[c1.x]);
    }
  };
  if (objective == Objective::cluster) {
    for (const Candidate& c0 : from_d0_) {
      if (c0.key + top1 + term_bound < need) break;
      scan(c0);
    }
  } else {
    // Spreading, s(b0, b1) must stay below (key0 + key1 - need) / 2, so only b1 near b0 can qualify: once the keys
    // are small (after the first rounds, a few units), a small ball. The b1 sit in per-row bit masks, so the ball
    // is visited row by row; where the ball holds more rows than there are b1, scanning them is cheaper.
    const auto gx = static_cast<std::size_t>(counts_[0]), gy = static_cast<std::size_t>(counts_[1]);
    for (const Candidate& c1 : from_d1_) {
      key_of_brick_[static_cast<std::size_t>(c1.brick)] = c1.key;
      const std::size_t row = static_cast<std::size_t>(c1.z) * gy + static_cast<std::size_t>(c1.y);
      row_bits_[row * words_per_row_ + static_cast<std::size_t>(c1.x) / 64] |= std::uint64_t{1} << (c1.x % 64);
    }
    for (const Candidate& c0 : from_d0_) {
      const std::int64_t slack = c0.key + top1 - need;  // 2·s(b0, b1) <= slack
      if (slack + term_bound < 0) break;
      // Largest squared distance whose term can be <= slack / 2, rounded up by a unit so rounding never loses one.
      const double reach = (static_cast<double>(slack) / 2 + 1) * to_real_;
      const double reach4 = reach * reach * reach * reach * (1 + 1e-12);
      const std::int64_t d2_max = reach4 >= static_cast<double>(max_squared_distance_)
                                      ? max_squared_distance_
                                      : static_cast<std::int64_t>(reach4);
      const std::int64_t radius = isqrt(d2_max);
      const std::int64_t k_lo = std::max<std::int64_t>(0, c0.z - radius),
                         k_hi = std::min<std::int64_t>(counts_[2] - 1, c0.z + radius);
      const std::int64_t j_lo = std::max<std::int64_t>(0, c0.y - radius),
                         j_hi = std::min<std::int64_t>(counts_[1] - 1, c0.y + radius);
      if (static_cast<std::size_t>((k_hi - k_lo + 1) * (j_hi - j_lo + 1)) > from_d1_.size()) {
        scan(c0);
        continue;
      }
      // Bricks (i, j, k) with (i - x0)² + (j - y0)² + (k - z0)² <= d2_max: rows outward from b0's, each row's
      // half-width shrinking as the row moves away (integer square roots by decrement, no sqrt per row).
      auto probe_row = [&](std::int64_t k, std::int64_t j, std::int64_t w) {
        ++steps;
        const std::uint64_t* bits =
            row_bits_.data() + (static_cast<std::size_t>(k) * gy + static_cast<std::size_t>(j)) * words_per_row_;
        if (words_per_row_ == 1 && bits[0] == 0) return;  // most rows hold no b1 at all
        const std::int64_t i_lo = std::max<std::int64_t>(0, c0.x - w);
        const std::int64_t i_hi = std::min<std::int64_t>(counts_[0] - 1, c0.x + w);
        for (std::int64_t word = i_lo / 64; word <= i_hi / 64; ++word) {
          const std::int64_t lo = std::max<std::int64_t>(i_lo - word * 64, 0);
          const std::int64_t hi = std::min<std::int64_t>(i_hi - word * 64, 63);
          std::uint64_t m = bits[word] & (~std::uint64_t{0} << lo) & (~std::uint64_t{0} >> (63 - hi));
          while (m != 0) {
            const std::int64_t i = word * 64 + std::countr_zero(m);
            m &= m - 1;
            const auto brick =
                static_cast<std::size_t>(i) + gx * (static_cast<std::size_t>(j) + gy * static_cast<std::size_t>(k));
            const std::int64_t key1 = key_of_brick_[brick];
            if (c0.key + key1 + term_bound >= need) {
              const std::int64_t* s =
                  kernel_slice(static_cast<std::int32_t>(c0.z - k), static_cast<std::int32_t>(c0.y - j), c0.x);
              consider(c0, key1, static_cast<std::int32_t>(brick), s[i]);
            }
          }
        }
      };
      std::int64_t wk = radius;
      for (std::int64_t dk = 0; dk <= radius; ++dk) {
        const std::int64_t rest_k = d2_max - dk * dk;
        while (wk * wk > rest_k) --wk;
        for (const std::int64_t k : {c0.z - dk, c0.z + dk}) {
          if (k < 0 || k >= counts_[2] || (dk == 0 && k != c0.z - dk)) continue;
          std::int64_t w = wk;
          for (std::int64_t dj = 0; dj <= wk; ++dj) {
            while (w * w > rest_k - dj * dj) --w;
            if (c0.y - dj >= 0) probe_row(k, c0.y - dj, w);
            if (dj > 0 && c0.y + dj < counts_[1]) probe_row(k, c0.y + dj, w);
          }
        }
      }
    }
    for (const Candidate& c1 : from_d1_) {
      const std::size_t row = static_cast<std::size_t>(c1.z) * gy + static_cast<std::size_t>(c1.y);
      row_bits_[row * words_per_row_ + static_cast<std::size_t>(c1.x) / 64] = 0;
    }
  }
  work += steps;
  if (best0 < 0) return std::nullopt;
  return Swap{BrickId(best0), BrickId(best1), 2 * static_cast<double>(best) * to_real_};
}

// ---------------------------------------------------------------------------------------------------------------
// Listing 2 and the rest

OptimizeStats optimize_distribution(const BrickGrid& grid, Distribution& dist, Objective objective,
                                    const OptimizeOptions& options) {
  check_options(options);
  check_distribution(dist, grid.brick_count());  // before the move, so a bad input is left as it was
  const auto brick_count = static_cast<std::int64_t>(grid.brick_count());
  OptimizeStats stats;
  // A swap trades a brick only one device of the pair holds; where every device holds every brick there is none.
  // Where no device holds two bricks, every device's Eq. 1 is 0 and stays 0 after any swap: none can gain.
  std::int64_t held = 0;
  bool full = true, single = true;
  for (const auto& list : dist.bricks_of) {
    held += static_cast<std::int64_t>(list.size());
    full = full && static_cast<std::int64_t>(list.size()) == brick_count;
    single = single && list.size() <= 1;
  }
  if (full || single) {
    stats.converged = true;
    return stats;
  }
  // devices × bricks > max ⟺ devices > max / bricks for integers: the products are never formed, so cannot overflow.
  const auto devices = static_cast<std::int64_t>(dist.bricks_of.size());
  if (devices > options.max_table_entries / brick_count || held > options.max_table_additions / brick_count) {
    stats.table_too_large = true;
    return stats;
  }
  QualityTracker tracker(grid, std::move(dist));
  const int device_count = tracker.device_count();
  const std::int64_t pairs_per_pass = std::int64_t{device_count} * (device_count - 1) / 2;
  // Round-robin tournament (circle method) over an even number of seats; an odd count leaves one seat empty.
  const int seats = device_count + (device_count % 2);
  std::vector<std::int64_t> last_change(static_cast<std::size_t>(device_count), -1);
  std::int64_t visit = 0;
  while (true) {
    ++stats.rounds;
    bool swapped = false;
    for (int round = 0; round + 1 < seats; ++round) {
      for (int i = 0; i < seats / 2; ++i) {
        const int p = i == 0 ? seats - 1 : (round + i) % (seats - 1);
        const int q = i == 0 ? round : (round - i + seats - 1) % (seats - 1);
        if (p >= device_count || q >= device_count) continue;  // the empty seat
        const DeviceId d0(std::min(p, q)), d1(std::max(p, q));
        const std::int64_t now = visit++;
        // This pair was last visited pairs_per_pass visits ago; if neither device changed since, the search
        // would find nothing again.
        if (std::max(last_change[d0.index()], last_change[d1.index()]) < now - pairs_per_pass) continue;
        if (stats.work >= options.max_work) {
          dist = std::move(tracker).release();
          return stats;
        }
        ++stats.pairs_searched;
        const auto best = tracker.best_swap(d0, d1, objective, options.rel_tolerance, stats.work);
        if (!best) continue;
        tracker.swap(d0, best->b0, d1, best->b1);
        stats.work += 2 * brick_count;  // two rows of A
        ++stats.swaps;
        last_change[d0.index()] = last_change[d1.index()] = now;
        swapped = true;
      }
    }
    if (!swapped) break;
  }
  stats.converged = true;
  dist = std::move(tracker).release();
  return stats;
}

std::string describe(const OptimizeStats& stats, const OptimizeOptions& options) {
  if (stats.table_too_large) {
    return "not run: its table of devices x bricks would pass " + std::to_string(options.max_table_entries) +
           " entries or " + std::to_string(options.max_table_additions) +
           " additions, so the distribution is Listing 1's (larger bricks or fewer devices bring it within reach)";
  }
  return std::to_string(stats.rounds) + " rounds, " + std::to_string(stats.swaps) + " swaps" +
         (stats.converged ? "" : ", stopped at its work budget: the distribution is partly optimised");
}

Distribution distribute(const BrickGrid& grid, const DistributionParams& params, OptimizeStats* stats) {
  if (params.capacity.empty()) throw std::invalid_argument("devices: expected at least one, got 0");
  Rng rng(params.seed);
  Distribution dist = initial_distribution(grid.brick_count(), params.capacity, is_redundant(params.variant), rng);
  OptimizeStats optimize_stats;
  if (params.optimize) {
    optimize_stats = optimize_distribution(
        grid, dist, is_clustered(params.variant) ? Objective::cluster : Objective::spread, params.optimize_options);
  }
  if (stats != nullptr) *stats = optimize_stats;
  return dist;
}

double redundancy_factor(const Distribution& dist, int brick_count) {
  if (brick_count < 1) throw std::invalid_argument("brick count: expected >= 1, got " + std::to_string(brick_count));
  check_brick_range(dist, brick_count);
  std::int64_t held = 0;
  for (const auto& list : dist.bricks_of) held += static_cast<std::int64_t>(list.size());
  return static_cast<double>(held) / brick_count;
}

std::vector<int> copies_per_brick(const Distribution& dist, int brick_count) {
  if (brick_count < 0) throw std::invalid_argument("brick count: expected >= 0, got " + std::to_string(brick_count));
  check_brick_range(dist, brick_count);
  std::vector<int> copies(static_cast<std::size_t>(brick_count), 0);
  for (const auto& list : dist.bricks_of) {
    for (BrickId b : list) ++copies[b.index()];
  }
  return copies;
}

int max_copies(const Distribution& dist, int brick_count) {
  const std::vector<int> copies = copies_per_brick(dist, brick_count);
  return copies.empty() ? 0 : *std::max_element(copies.begin(), copies.end());
}

std::vector<std::vector<DeviceId>> holders_of(const Distribution& dist, int brick_count) {
  if (brick_count < 0) throw std::invalid_argument("brick count: expected >= 0, got " + std::to_string(brick_count));
  check_brick_range(dist, brick_count);
  std::vector<std::vector<DeviceId>> holders(static_cast<std::size_t>(brick_count));
  for (int d = 0; d < dist.device_count(); ++d) {
    for (BrickId b : dist.bricks_of[d]) holders[b.index()].emplace_back(d);
  }
  return holders;
}

}  // namespace brickyard
