#pragma once
// What established distributed renderers do instead of the paper's scheme, as pure functions: which device holds
// and renders which brick. sim/ wires them into the frame loop on the same costs, memory and network as the paper's
// variants (experiments/README.md, `policy.baseline`, says which system each stands for and what is simplified).
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "core/distribution.hpp"
#include "core/ids.hpp"
#include "core/rng.hpp"

namespace brickyard {

enum class BaselineKind {
  none,         // the paper's scheme (policy.variant decides)
  round_robin,  // static sort-last: brick b on device b mod D, one copy, no run-time balancing (Peterka et al. 2008)
  contiguous,   // static: contiguous runs of bricks in id order per device (VisIt: contiguous blocks together)
  random,       // static: bricks dealt to devices in a seeded random order (VisIt: random assignment)
  replicated,   // the paper's redundant distribution; each brick's work shared evenly by its holders (OSPRay MPI)
  lpt,          // one copy that migrates: LPT of the last frame's costs, moved bricks sent over the network (DIY)
  equalizer,    // contiguous ranges re-split from the last frame's device times with damping (Equalizer)
};

// "round-robin", "contiguous", "random", "replicated", "lpt", "equalizer" or "none"; throws std::invalid_argument
// listing the names.
BaselineKind parse_baseline_kind(std::string_view name);
std::string_view to_string(BaselineKind k);

// One copy of each brick, dealt out in `order` (a permutation of the brick ids): brick order[i] goes to device
// i mod D, skipping devices already full (capacity[d] bricks); a brick no device has room for stays unassigned
// (DeviceId(-1)). owner[b] is indexed by brick id. Throws std::invalid_argument for no devices or a negative capacity.
std::vector<DeviceId> deal_round_robin(std::span<const std::int32_t> order, std::span<const int> capacity);

// Static assignments (one copy per brick, owner[b] per brick id):
//   round_robin: deal_round_robin over the ids in order (brick b on b mod D while there is room);
//   contiguous:  device d takes the ids [floor(d·N/D), floor((d+1)·N/D)), a full device passing the rest on to the
//                next device with room;
//   random:      deal_round_robin over a Fisher–Yates permutation of the ids drawn from rng.
std::vector<DeviceId> round_robin_owners(int bricks, std::span<const int> capacity);
std::vector<DeviceId> contiguous_owners(int bricks, std::span<const int> capacity);
std::vector<DeviceId> random_owners(int bricks, std::span<const int> capacity, Rng& rng);

// The distribution of one copy per brick (unassigned bricks are held by nobody).
Distribution distribution_of_owners(std::span<const DeviceId> owner, int devices);

// DIY-style longest processing time first. Bricks by estimate descending (stable, ties by id), each to the device
// with the smallest load so far among those with room left (capacity[d] bricks in this pass); on equal loads the
// brick's current owner wins, then the lowest id. With speeds (empty: all 1) a device's load is Σ estimate / speed
// and the brick goes where its load after adding it is smallest. Returns the new owner per brick; a brick with no
// room anywhere keeps DeviceId(-1). Throws std::invalid_argument for mismatched sizes or no devices.
std::vector<DeviceId> lpt_owners(std::span<const double> estimate, std::span<const DeviceId> current,
                                 std::span<const int> capacity, std::span<const double> speeds);

// Equalizer's load equalizer over a 1-D order of the bricks. Device d renders the range [bounds[d], bounds[d+1]) of
// the brick order, in brick units (a fraction of a brick is that fraction of its work); bounds[0] = 0 and
// bounds[D] = N. Each device holds a fixed window of bricks, [window_lo[d], window_hi[d]) (its memory), and its range
// never leaves it.
struct EqualizerWindows {
  std::vector<double> lo, hi;  // per device, in brick units
};

// Windows for the first frame's even split bounds[d] = d·N/D: capacity[d] whole bricks centred on device d's range,
// shifted to stay inside [0, N). Throws std::invalid_argument for no devices or a negative capacity.
EqualizerWindows equalizer_windows(int bricks, std::span<const int> capacity);
// The first frame's even split: D + 1 bounds.
std::vector<double> equalizer_even_bounds(int bricks, int devices);

// The next frame's bounds from the last one's. Like Equalizer, it knows only each device's time for its range and
// assumes the work is spread evenly within a range: density_d = time[d] · speed[d] / (bounds[d+1] - bounds[d])
// (a range of zero length takes the mean density). It then cuts the cumulative work into shares proportional to the
// speeds (empty: all 1), and moves every bound only (1 - damping) of the way from the old to the ideal cut (damping
// 0: straight to the ideal, 1: never moves). Each inner bound is finally clamped into what both neighbours' windows
// allow, [lo[d], hi[d-1]], which keeps the bounds ordered. Throws std::invalid_argument for sizes that do not match
// or a damping outside [0, 1].
std::vector<double> equalizer_rebalance(std::span<const double> bounds, std::span<const double> time,
                                        std::span<const double> speeds, const EqualizerWindows& windows,
                                        double damping);

// A share of one brick's work rendered by one device.
struct BrickShare {
  BrickId brick;
  DeviceId device;
  double fraction{1};  // of the brick's work and screen footprint
};

// The shares of the equalizer's ranges: for every device, the bricks its range overlaps by more than 1e-9, in brick
// order, with the overlap as fraction.
std::vector<BrickShare> equalizer_shares(std::span<const double> bounds);

// The distribution the equalizer's windows hold: device d holds every brick its window overlaps.
Distribution distribution_of_windows(const EqualizerWindows& windows, int bricks);

}  // namespace brickyard
