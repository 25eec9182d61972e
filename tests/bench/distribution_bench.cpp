// Listing 1 + Listing 2 (init + optimise, standard variant) from a fixed seed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "core/distribution.hpp"

namespace brickyard {
namespace {

// Args: devices, bricks. The bricks form an n × n × n grid (27 → 3³, 4096 → 16³, 32768 → 32³) and every device
// holds floor(3 × bricks / devices), about three copies of each brick: 10 per device for 8 devices and 27 bricks
// (the paper's setup), 192 for 64 devices and 4096 bricks, 96 for 1024 devices and 32768 bricks.
void BM_OptimizeDistribution(benchmark::State& state) {
  const auto devices = static_cast<int>(state.range(0));
  const auto bricks = static_cast<int>(state.range(1));
  const auto side = static_cast<std::int64_t>(std::llround(std::cbrt(bricks)));
  const BrickGrid grid({side, side, side}, 1);
  const DistributionParams params{.capacity = std::vector<int>(static_cast<std::size_t>(devices), 3 * bricks / devices),
                                  .seed = 1};
  OptimizeStats stats;
  for (auto _ : state) {
    Distribution dist = distribute(grid, params, &stats);
    benchmark::DoNotOptimize(dist);
  }
  state.counters["rounds"] = stats.rounds;
  state.counters["swaps"] = static_cast<double>(stats.swaps);
  state.counters["pairs_searched"] = static_cast<double>(stats.pairs_searched);
  state.counters["work"] = static_cast<double>(stats.work);
  state.counters["converged"] = stats.converged ? 1 : 0;
}
BENCHMARK(BM_OptimizeDistribution)->Args({8, 27})->Args({64, 4096})->Unit(benchmark::kMillisecond);

// The simulator's scale.json size: the default work budget binds here, so this measures what "a few seconds" is.
BENCHMARK(BM_OptimizeDistribution)
    ->Name("BM_DistributeAtScale")
    ->Args({1024, 32768})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace brickyard
