#pragma once
// Brick → device distribution: Listing 1 (fair random init) and Listing 2 (swap optimisation of Eq. 1).
#include <cstdint>
#include <span>
#include <string_view>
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
// leaves the list; a brick that fits on no remaining device is dropped; with redundancy=false every brick is
// placed at most once. capacity[d] = bricks device d can hold.
Distribution initial_distribution(int brick_count, std::span<const int> capacity, bool redundancy, Rng& rng);

// Eq. 1 for one device: sum over ordered pairs (b0, b1) of sqrt(|b0 - b1|) in grid coordinates.
double device_quality(const BrickGrid& grid, std::span<const BrickId> bricks);

enum class Objective { spread, cluster };  // spread maximises Eq. 1; cluster maximises its inverse (minimises it)

struct OptimizeStats {
  int rounds{0};          // passes over all device pairs
  std::int64_t swaps{0};  // swaps applied
};

// Listing 2 with the best swap per device pair, evaluated by incremental Eq. 1 deltas; a swap is applied only
// when it improves the pair's quality by more than rel_tolerance × |current|, so it always terminates.
OptimizeStats optimize_distribution(const BrickGrid& grid, Distribution& dist, Objective objective,
                                    double rel_tolerance = 1e-12);

struct DistributionParams {
  std::vector<int> capacity;  // bricks per device
  DistributionVariant variant{DistributionVariant::standard};
  std::uint64_t seed{1};
  bool optimize{true};
};

// Init + optimise for a variant. Deterministic in the seed.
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
