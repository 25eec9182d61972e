#pragma once
// Brick → device distribution: Listing 1 (fair random init) and Listing 2 (swap optimisation of Eq. 1).
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/ids.hpp"
#include "core/rng.hpp"

namespace brickyard {

enum class DistributionVariant { standard, cluster, no_redundancy, cluster_no_redundancy };

// "standard" → DistributionVariant::standard etc.; throws std::invalid_argument listing the valid names.
DistributionVariant parse_distribution_variant(std::string_view name);
std::string_view to_string(DistributionVariant v);
constexpr bool is_redundant(DistributionVariant v) {
  return v == DistributionVariant::standard || v == DistributionVariant::cluster;
}
constexpr bool is_clustered(DistributionVariant v) {
  return v == DistributionVariant::cluster || v == DistributionVariant::cluster_no_redundancy;
}

// bricks_of[d] = the bricks device d holds, sorted ascending, no duplicates.
struct Distribution {
  std::vector<std::vector<BrickId>> bricks_of;
  [[nodiscard]] int device_count() const { return static_cast<int>(bricks_of.size()); }
};

// Listing 1, as its text intends: fair reshuffled round robin over shuffled devices and bricks; a full device
// leaves the list; a brick that fits on no remaining device is dropped; the brick list is reshuffled when it wraps,
// the device list only when no brick is pending. With redundancy=false every brick is placed at most once, so
// bricks spread as evenly as the capacities allow. With redundancy, a final repair moves copies from the most to
// the least copied bricks until copy counts differ by at most one (criterion (b); Listing 1 alone misses it
// for about one seed in three with 4 devices × 48 of 64 bricks). capacity[d] = bricks device d can hold (above
// brick_count it holds every brick). Throws std::invalid_argument for a negative brick count or capacity.
Distribution initial_distribution(int brick_count, std::span<const int> capacity, bool redundancy, Rng& rng);

// Eq. 1 for one device: sum over ordered pairs (b0, b1) of sqrt(|b0 - b1|) in grid coordinates, computed in full
// (O(bricks²), compensated); the reference the incremental bookkeeping is checked against.
double device_quality(const BrickGrid& grid, std::span<const BrickId> bricks);

enum class Objective { spread, cluster };  // spread maximises Eq. 1; cluster maximises its inverse (minimises it)

struct OptimizeOptions {
  // A swap is applied only when it improves q(d0) + q(d1) by more than rel_tolerance × (q(d0) + q(d1)).
  double rel_tolerance{1e-12};
  // Work budget in elementary steps: bricks gathered and candidate swaps evaluated by the searches, grid rows they
  // probe, entries of A rewritten by the swaps (2 × bricks per swap). Checked before each pair search, so the
  // result stays deterministic, unlike a time limit. A 64-device, 4096-brick scene converges within about 3.3e8;
  // the default binds only at about a thousand devices and tens of thousands of bricks, which then stop after a
  // few seconds of swaps (1024 devices × 32768 bricks: about 15k swaps per 2^30) with a valid, partly optimised
  // distribution and OptimizeStats::converged == false.
  std::int64_t max_work{std::int64_t{1} << 31};
  // Bounds on the table that Listing 2 builds before its first swap (QualityTracker): its entries (devices × bricks,
  // 8 bytes each) and the additions that fill it (bricks held in all × bricks). Past either, Listing 2 does not run:
  // the distribution stays as Listing 1 made it and OptimizeStats::table_too_large is set, instead of hours of set-up
  // or more memory than the machine has (1024³ voxels in 8³ bricks on 4 devices holding 500k bricks each: 4.4e12
  // additions). The defaults, 2^28 entries (2 GiB) and 2^36 additions (well under a minute), leave room for the
  // largest scene above (1024 devices × 96 of 32768 bricks: 2^25 entries, 3.2e9 additions, about 2 s).
  std::int64_t max_table_entries{std::int64_t{1} << 28};
  std::int64_t max_table_additions{std::int64_t{1} << 36};
};

struct OptimizeStats {
  int rounds{0};                   // passes over all device pairs begun
  std::int64_t swaps{0};           // swaps applied
  std::int64_t pairs_searched{0};  // device pairs whose best swap was searched (unchanged pairs are skipped)
  std::int64_t work{0};            // elementary steps spent, see OptimizeOptions::max_work
  bool converged{false};           // a full pass made no swap, or none can gain (all hold all, or none holds two)
  bool table_too_large{false};     // Listing 2 did not run: its table passes a bound of OptimizeOptions
};

// How Listing 2 ended, for people: "3 rounds, 52 swaps", with ", stopped at its work budget" where it did not
// converge, or "not run: its table ... would pass 268435456 entries or 68719476736 additions" (the bounds of options).
std::string describe(const OptimizeStats& stats, const OptimizeOptions& options = {});

// Listing 2 with the best swap per device pair, evaluated by incremental Eq. 1 deltas (QualityTracker); passes
// over all device pairs until one makes no swap. Pairs are visited in round-robin tournament order (every device
// meets one partner per tournament round), so a pass cut short by max_work has treated all devices alike. A pair
// neither of whose devices changed since its last search is not searched again: it cannot have gained a swap.
// Throws std::invalid_argument for a distribution that is not sorted and duplicate-free or names a brick outside
// the grid, a negative or non-finite tolerance, or a negative work budget.
OptimizeStats optimize_distribution(const BrickGrid& grid, Distribution& dist, Objective objective,
                                    const OptimizeOptions& options = {});

// Incremental Eq. 1 for Listing 2. Keeps, per device d and brick b, A[d][b] = sum over x in B(d) of
// sqrt(|b - x|), so the change of q(d0) + q(d1) when b0 (from d0) and b1 (from d1) trade places is O(1):
//   delta = 2·[(A[d0][b1] - s(b0,b1) - A[d0][b0]) + (A[d1][b0] - s(b0,b1) - A[d1][b1])],
// and applying it costs O(bricks). A holds fixed-point integers, value × 2^f with f = 60 - ceil(log2(largest device
// × largest term)), so no sum can overflow and one term is rounded by at most 2^-(f+1) (below 1e-13 for devices
// of up to 10^4 bricks on a 32³ grid). Sums are then exact: the bookkeeping never drifts from a full
// recomputation, a swap's gain is exact, and Listing 2 terminates for certain. The table takes 8 × devices × bricks
// bytes (256 MiB for 1024 devices × 32768 bricks) and costs O(bricks held × bricks) to build (about 2 s there);
// the terms come from a kernel over all grid offsets, about two table rows in size.
class QualityTracker {
 public:
  struct Swap {
    BrickId b0;   // leaves d0 for d1
    BrickId b1;   // leaves d1 for d0
    double gain;  // improvement of the objective: +delta for spread, -delta for cluster
  };

  // Throws std::invalid_argument as optimize_distribution does.
  QualityTracker(const BrickGrid& grid, Distribution dist);

  [[nodiscard]] const Distribution& distribution() const { return dist_; }
  [[nodiscard]] Distribution release() && { return std::move(dist_); }
  [[nodiscard]] int device_count() const { return dist_.device_count(); }
  [[nodiscard]] double quality(DeviceId d) const { return quality_[d.index()]; }  // Eq. 1 of device d
  [[nodiscard]] double total_quality() const;
  [[nodiscard]] bool holds(DeviceId d, BrickId b) const;
  // sqrt(|a - b|) as the tracker sees it (a fixed-point term converted back).
  [[nodiscard]] double term(BrickId a, BrickId b) const;

  // Change of q(d0) + q(d1) if b0 and b1 traded places; O(1). Throws std::invalid_argument unless d0 holds b0 and
  // not b1 and d1 holds b1 and not b0 (that check is O(log bricks)).
  [[nodiscard]] double swap_delta(DeviceId d0, BrickId b0, DeviceId d1, BrickId b1) const;
  // Applies that swap; O(bricks). Same precondition, same exception.
  void swap(DeviceId d0, BrickId b0, DeviceId d1, BrickId b1);

  // The most beneficial valid swap between d0 and d1 for the objective, if its gain exceeds
  // rel_tolerance × (q(d0) + q(d1)); ties go to the smallest (b0, b1). Exact branch and bound: the gain is
  // key(b0) + key(b1) - 2·s(b0, b1) (spread), so candidates go by descending key and, when spreading, only b1 within
  // the distance the keys leave room for are looked at (a ball probed through per-grid-row bit masks). Adds the
  // steps it spent to `work`. Uses the tracker's scratch space, hence not const.
  std::optional<Swap> best_swap(DeviceId d0, DeviceId d1, Objective objective, double rel_tolerance,
                                std::int64_t& work);

 private:
  struct Candidate {
    std::int64_t key;  // the part of the half gain that depends on this brick alone
    std::int32_t brick;
    std::int32_t x, y, z;  // grid coordinates, here so the search reads one array
  };

  // The kernel's terms from brick column i0 to every brick column of the grid row at offsets (dk, dj).
  [[nodiscard]] const std::int64_t* kernel_slice(std::int32_t dk, std::int32_t dj, std::int32_t i0) const;
  [[nodiscard]] std::int64_t fixed_term(BrickId a, BrickId b) const;
  [[nodiscard]] std::int64_t a(DeviceId d, BrickId b) const { return a_[d.index() * brick_count_ + b.index()]; }
  void check_swap(DeviceId d0, BrickId b0, DeviceId d1, BrickId b1) const;
  void recompute_quality(DeviceId d);
  // A[d][x] = sum of s(x, b) over the bricks b of d, for every brick x.
  void fill_row(std::size_t d);
  // A[d0][x] += s(x, b1) - s(x, b0), A[d1][x] -= the same, for every brick x.
  void move_rows(std::size_t d0, BrickId b0, std::size_t d1, BrickId b1);

  std::array<std::int32_t, 3> counts_{};
  std::size_t brick_count_{0};
  std::vector<std::array<std::int32_t, 3>> coord_;  // brick id → grid coordinates
  int fraction_bits_{0};                            // fixed point: value × 2^fraction_bits_
  double to_real_{1};                               // 2^-fraction_bits_
  std::int64_t max_squared_distance_{0};
  // Fixed s for every offset: index (|dk| × counts_[1] + |dj|) × kernel_row_ + (counts_[0] - 1 + di).
  std::vector<std::int64_t> kernel_;
  std::size_t kernel_row_{0};
  std::int64_t min_term_{0}, max_term_{0};  // over distinct bricks
  std::vector<std::int64_t> a_;             // A, devices × bricks, row-major
  std::vector<double> quality_;
  Distribution dist_;
  // best_swap scratch: the candidates, and (spread) d1's candidates by brick and as per-grid-row bit masks.
  std::vector<Candidate> from_d0_, from_d1_;
  std::vector<std::int64_t> key_of_brick_;
  std::vector<std::uint64_t> row_bits_;
  std::size_t words_per_row_{1};
};

struct DistributionParams {
  std::vector<int> capacity;  // bricks per device
  DistributionVariant variant{DistributionVariant::standard};
  std::uint64_t seed{1};
  bool optimize{true};
  OptimizeOptions optimize_options{};
};

// Init + optimise for a variant. Deterministic in the seed. Throws std::invalid_argument for no devices or a
// negative capacity.
Distribution distribute(const BrickGrid& grid, const DistributionParams& params, OptimizeStats* stats = nullptr);

// Eq. 3: sum over devices of bricks held / number of bricks.
double redundancy_factor(const Distribution& dist, int brick_count);
// copies[b] = how many devices hold brick b.
std::vector<int> copies_per_brick(const Distribution& dist, int brick_count);
// b of Eq. 2: the largest number of copies of any brick (0 for an empty distribution).
int max_copies(const Distribution& dist, int brick_count);
// holders[b] = devices holding brick b, ascending.
std::vector<std::vector<DeviceId>> holders_of(const Distribution& dist, int brick_count);

}  // namespace brickyard
