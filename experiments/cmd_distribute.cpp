// brickyard distribute: Listing 1 + Listing 2 for one configuration, and the quality of the result.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <stdexcept>

#include "core/brick_grid.hpp"
#include "core/distribution.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"

namespace brickyard {

namespace {

// Smallest grid distance between two bricks of one device (NaN with fewer than two bricks): how spread it is.
double min_distance(const BrickGrid& grid, const std::vector<BrickId>& bricks) {
  double best = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t a = 0; a < bricks.size(); ++a) {
    for (std::size_t b = a + 1; b < bricks.size(); ++b) {
      const double d = grid.grid_distance(bricks[a], bricks[b]);
      if (!(d >= best)) best = d;
    }
  }
  return best;
}

DistributionVariant variant_option(const std::string& name) {
  try {
    return parse_distribution_variant(name);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--variant: ") + e.what());
  }
}

}  // namespace

int cmd_distribute(int argc, char** argv) {
  po::options_description options("options", 120, 60);
  // One option per line reads better than what the formatter makes of the chain.
  // clang-format off
  options.add_options()
      ("volume", po::value<std::string>()->required(), "volume size in voxels: X (a cube) or X,Y,Z")
      ("brick-size", po::value<std::int64_t>()->required(), "brick edge in voxels (edge bricks may be smaller)")
      ("devices", po::value<std::int64_t>()->required(), "number of devices")
      ("bricks-per-device", po::value<std::int64_t>(), "capacity of every device in bricks")
      ("memory-mib", po::value<std::int64_t>(), "device memory in MiB (capacity = what fits after the reserve)")
      ("reserve-mib", po::value<std::int64_t>()->default_value(128), "with --memory-mib: MiB kept for images")
      ("voxel-bytes", po::value<std::int64_t>()->default_value(2), "with --memory-mib: bytes per voxel")
      ("variant", po::value<std::string>()->default_value("standard"),
       "standard | cluster | no-redundancy | cluster-no-redundancy")
      ("seed", po::value<std::int64_t>()->default_value(1), "seed of Listing 1's shuffles")
      ("no-optimize", "skip Listing 2 (keep the random fair initial distribution)")
      ("json", "print the result as one JSON document on stdout");
  // clang-format on
  const CommandSpec spec{"distribute",
                         "--volume X[,Y,Z] --brick-size S --devices D (--bricks-per-device N | --memory-mib M "
                         "[--reserve-mib R] [--voxel-bytes B]) [--variant V] [--seed N] [--no-optimize] [--json]",
                         "Distributes the bricks of a volume over devices (Listing 1, then Listing 2 on Eq. 1) and "
                         "reports every device's bricks, its quality (Eq. 1) and the redundancy factor (Eq. 3)."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, nullptr, argc, argv, vm)) return 0;

  const Extent3 volume = parse_volume(vm["volume"].as<std::string>(), "--volume");
  const std::int64_t brick_size = option_int(vm, "brick-size", 1, std::int64_t{1} << 30);
  const int devices = static_cast<int>(option_int(vm, "devices", 1, 1 << 20));
  const auto seed = static_cast<std::uint64_t>(option_int(vm, "seed", 0, INT64_MAX));
  const DistributionVariant variant = variant_option(vm["variant"].as<std::string>());
  const bool by_count = vm.count("bricks-per-device") != 0;
  if (by_count == (vm.count("memory-mib") != 0)) {
    throw InputError("brickyard distribute: expected exactly one of --bricks-per-device and --memory-mib, got " +
                     std::string(by_count ? "both" : "neither"));
  }
  if (by_count && (!vm["reserve-mib"].defaulted() || !vm["voxel-bytes"].defaulted())) {
    throw InputError(
        "brickyard distribute: --reserve-mib and --voxel-bytes go with --memory-mib, not with "
        "--bricks-per-device");
  }

  const BrickGrid grid(volume, brick_size);
  int capacity = 0;
  if (by_count) {
    capacity = static_cast<int>(option_int(vm, "bricks-per-device", 1, 1 << 30));
  } else {
    const std::int64_t memory = option_int(vm, "memory-mib", 1, std::int64_t{1} << 40);
    const std::int64_t reserve = option_int(vm, "reserve-mib", 0, std::int64_t{1} << 40);
    const int voxel_bytes = static_cast<int>(option_int(vm, "voxel-bytes", 1, 16));
    const std::int64_t brick_bytes = grid.max_device_bytes(voxel_bytes);
    if (mib(memory) - mib(reserve) < brick_bytes) {
      throw InputError("--memory-mib: expected room for at least one brick of " + std::to_string(brick_bytes) +
                       " bytes (" + fixed(static_cast<double>(brick_bytes) / mib(1), 1) +
                       " MiB) after the reserve of " + std::to_string(reserve) + " MiB, got " + std::to_string(memory) +
                       " MiB");
    }
    capacity = bricks_per_device(mib(memory), mib(reserve), brick_bytes);
  }

  const int bricks = grid.brick_count();
  const std::int64_t device_bytes = grid.max_device_bytes(static_cast<int>(vm["voxel-bytes"].as<std::int64_t>()));
  // As brickyard run refuses it: a brick that lies on no device could never be rendered.
  if (static_cast<std::int64_t>(capacity) * devices < bricks) {
    const std::int64_t per_device = (bricks + devices - 1) / devices;
    std::string fix;
    if (by_count) {
      fix = "--bricks-per-device " + std::to_string(per_device) + " or more";
    } else {
      const std::int64_t reserve = vm["reserve-mib"].as<std::int64_t>();
      fix = "--memory-mib " + std::to_string(reserve + (per_device * device_bytes + mib(1) - 1) / mib(1)) + " or more";
    }
    throw InputError("brickyard distribute: expected room for each of the " + std::to_string(bricks) +
                     " bricks at least once, got room for " +
                     std::to_string(static_cast<std::int64_t>(capacity) * devices) + " on " + std::to_string(devices) +
                     " devices of " + std::to_string(capacity) + " bricks (" + fix + ", or more --devices)");
  }

  DistributionParams params;
  params.capacity.assign(static_cast<std::size_t>(devices), capacity);
  params.variant = variant;
  params.seed = seed;
  params.optimize = vm.count("no-optimize") == 0;
  OptimizeStats stats;
  const Distribution dist = distribute(grid, params, &stats);
  const std::vector<int> copies = copies_per_brick(dist, bricks);
  if (const auto none = std::count(copies.begin(), copies.end(), 0); none > 0) {
    throw InputError("brickyard distribute: expected every brick on some device, got " + std::to_string(none) + " of " +
                     std::to_string(bricks) + " bricks on none (give the devices room for more bricks)");
  }

  // Eq. 1 and the minimum distance visit every pair of a device's bricks: for millions of bricks that is long.
  double pairs = 0;
  for (const auto& held : dist.bricks_of) {
    const auto n = static_cast<double>(held.size());
    pairs += 0.5 * n * (n - 1);
  }
  if (pairs > 1e9) {
    char count[32];
    std::snprintf(count, sizeof count, "%.2g", pairs);
    std::cerr << "brickyard distribute: evaluating Eq. 1 and the minimum distance over " << count
              << " brick pairs, which can take minutes (3.3e+10 took 9 minutes on a 2-core machine)" << std::endl;
  }
  std::vector<double> quality;
  quality.reserve(static_cast<std::size_t>(devices));
  for (const auto& held : dist.bricks_of) quality.push_back(device_quality(grid, held));
  const double redundancy = redundancy_factor(dist, bricks);

  if (vm.count("json") != 0) {
    Json doc;
    const auto counts = grid.counts();
    doc["grid"] = {counts[0], counts[1], counts[2]};
    Json coords = Json::array();
    for (int b = 0; b < bricks; ++b) {
      const BrickCoord c = grid.coord(BrickId(b));
      coords.push_back({c.i, c.j, c.k});
    }
    doc["bricks"] = std::move(coords);
    Json held_by = Json::array();
    for (const auto& held : dist.bricks_of) {
      Json ids = Json::array();
      for (const BrickId b : held) ids.push_back(b.value());
      held_by.push_back(std::move(ids));
    }
    doc["devices"] = std::move(held_by);
    doc["quality"] = quality;
    doc["redundancy"] = redundancy;
    print_json(doc);
    return 0;
  }

  const auto counts = grid.counts();
  std::cerr << "grid " << counts[0] << "x" << counts[1] << "x" << counts[2] << " = " << bricks << " bricks of "
            << brick_size << "^3 voxels";
  if (!by_count) std::cerr << " (" << device_bytes << " bytes each with ghost voxels)";
  std::cerr << ", " << devices << " devices of " << capacity << " bricks, variant " << to_string(variant) << ", seed "
            << seed << "\n";
  std::cerr << "quality (Eq. 1): the sum over ordered pairs of a device's bricks of sqrt(their distance); distances "
               "between brick-grid coordinates, in brick edges ("
            << brick_size << " voxels)\n\n";
  TextTable table({"device", "bricks", "quality (Eq. 1)", "min distance (brick edges)"});
  double total_quality = 0;
  for (int d = 0; d < devices; ++d) {
    const auto& held = dist.bricks_of[static_cast<std::size_t>(d)];
    total_quality += quality[static_cast<std::size_t>(d)];
    table.add_row({std::to_string(d), std::to_string(held.size()), fixed(quality[static_cast<std::size_t>(d)], 3),
                   fixed(min_distance(grid, held), 3)});
  }
  table.print(std::cerr);
  std::cerr << "\nredundancy (Eq. 3) " << fixed(redundancy, 4) << " copies per brick on average, copies per brick "
            << *std::min_element(copies.begin(), copies.end()) << ".." << max_copies(dist, bricks) << ", total quality "
            << fixed(total_quality, 3) << '\n';
  if (params.optimize) std::cerr << "Listing 2: " << describe(stats) << '\n';
  return 0;
}

}  // namespace brickyard
