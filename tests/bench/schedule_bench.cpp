// Per-frame work of the frame loop: job trees (split, merge, estimates) and the schedulers, plus the schedulers'
// quality on paper-like instances. Inputs are built outside the timed loops.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/job_tree.hpp"
#include "core/rng.hpp"
#include "core/scheduler.hpp"

namespace brickyard {
namespace {

struct Instance {
  ScheduleProblem problem;
  JobSet jobs;
};

// Pareto(α) costs, x_m = 1: with α = 1.5 a few jobs dominate a frame, as when the camera is close to a few bricks.
double pareto(Rng& rng, double alpha) { return std::pow(1.0 - rng.uniform01(), -1.0 / alpha); }

// n jobs on `devices` devices, each held by `holders` distinct random devices (the paper: 27 bricks, 8 devices of 10
// bricks each, so about 3 copies per brick).
Instance random_instance(std::uint64_t seed, std::int64_t n, std::int64_t devices, int holders, double alpha) {
  Rng rng(seed);
  Instance in;
  in.problem.devices = static_cast<int>(devices);
  std::vector<DeviceId> all;
  for (int d = 0; d < in.problem.devices; ++d) all.emplace_back(d);
  const auto h = static_cast<std::size_t>(std::min<std::int64_t>(holders, devices));
  for (std::int64_t j = 0; j < n; ++j) {
    for (std::size_t k = 0; k < h; ++k) std::swap(all[k], all[k + rng.below(all.size() - k)]);  // partial Fisher–Yates
    in.jobs.add(pareto(rng, alpha), std::span<const DeviceId>(all.data(), h), BrickId(static_cast<std::int32_t>(j)));
  }
  return in;
}

// The simulator's call: a workspace and a Schedule reused from frame to frame.
void BM_ScheduleGreedy(benchmark::State& state) {
  const Instance in = random_instance(1, state.range(0), state.range(1), 3, 1.5);
  ScheduleWorkspace ws;
  Schedule out;
  for (auto _ : state) {
    schedule_greedy(in.problem, in.jobs, ws, out);
    benchmark::DoNotOptimize(out.makespan);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ScheduleGreedy)->Args({27, 8})->Args({100000, 1024})->Unit(benchmark::kMicrosecond);

// The value-returning overload: what allocating a fresh workspace and Schedule per call costs.
void BM_ScheduleGreedyFresh(benchmark::State& state) {
  const Instance in = random_instance(1, state.range(0), state.range(1), 3, 1.5);
  for (auto _ : state) benchmark::DoNotOptimize(schedule_greedy(in.problem, in.jobs).makespan);
}
BENCHMARK(BM_ScheduleGreedyFresh)->Args({27, 8})->Unit(benchmark::kMicrosecond);

// Cycles through 64 instances: local search time depends on the instance.
void BM_ScheduleImproved(benchmark::State& state) {
  std::vector<Instance> instances;
  for (std::uint64_t s = 0; s < 64; ++s)
    instances.push_back(random_instance(100 + s, state.range(0), state.range(1), 3, 1.5));
  ScheduleWorkspace ws;
  Schedule out;
  std::size_t i = 0;
  for (auto _ : state) {
    const Instance& in = instances[i++ % instances.size()];
    schedule_improved(in.problem, in.jobs, ws, out);
    benchmark::DoNotOptimize(out.makespan);
  }
}
BENCHMARK(BM_ScheduleImproved)->Args({27, 8})->Args({200, 8})->Args({100000, 1024})->Unit(benchmark::kMicrosecond);

// Quality, not speed: greedy, improved and exact on `instances` paper-like instances (27 jobs, 8 devices, 3 holders,
// Pareto costs with α = range(2) / 10). Counters: mean and largest relative gain of improved over greedy, the share
// of instances it improves, and both heuristics' mean excess over the optimum and over the lower bound.
void BM_SchedulerQuality(benchmark::State& state) {
  const double alpha = static_cast<double>(state.range(2)) / 10.0;
  const int count = 100;
  std::vector<Instance> instances;
  for (int s = 0; s < count; ++s) {
    instances.push_back(
        random_instance(1000 + static_cast<std::uint64_t>(s), state.range(0), state.range(1), 3, alpha));
  }
  double gain = 0, gain_max = 0, improved_count = 0, greedy_excess = 0, improved_excess = 0, lb_gap = 0;
  for (auto _ : state) {
    gain = gain_max = improved_count = greedy_excess = improved_excess = lb_gap = 0;
    for (const Instance& in : instances) {
      const Schedule g = schedule_greedy(in.problem, in.jobs);
      const Schedule i = schedule_improved(in.problem, in.jobs);
      const Schedule e = schedule_exact(in.problem, in.jobs);
      const double rel = (g.makespan - i.makespan) / g.makespan;
      gain += rel;
      gain_max = std::max(gain_max, rel);
      improved_count += i.makespan < g.makespan ? 1 : 0;
      greedy_excess += g.makespan / e.makespan - 1;
      improved_excess += i.makespan / e.makespan - 1;
      lb_gap += e.makespan / e.lower_bound - 1;
    }
  }
  state.counters["improved_gain_mean"] = gain / count;
  state.counters["improved_gain_max"] = gain_max;
  state.counters["improved_share"] = improved_count / count;
  state.counters["greedy_over_opt"] = greedy_excess / count;
  state.counters["improved_over_opt"] = improved_excess / count;
  state.counters["opt_over_lb"] = lb_gap / count;
}
BENCHMARK(BM_SchedulerQuality)->Args({27, 8, 15})->Iterations(1)->Unit(benchmark::kMillisecond);

// One frame of the frame loop's job generation: costs of the current leaves → set_estimates → Eq. 2 → update, for
// range(0)³ bricks of 352³ and range(1) devices. Brick weights alternate between two heavy-tailed sets, so every frame
// both splits and merges.
void BM_JobForestFrame(benchmark::State& state) {
  const std::int64_t per_axis = state.range(0);
  const BrickGrid grid({per_axis * 352 - 32, per_axis * 352 - 32, per_axis * 352 - 32}, 352);
  const auto bricks = static_cast<std::size_t>(grid.brick_count());
  Rng rng(7);
  std::vector<double> weight[2];
  for (auto& w : weight) {
    for (std::size_t b = 0; b < bricks; ++b) w.push_back(pareto(rng, 1.5));
  }
  JobForest forest(grid, 1.0);
  std::vector<double> costs;
  const SplitLimits limits{};
  std::size_t frame = 0, jobs = 0;
  for (auto _ : state) {
    const std::vector<double>& w = weight[frame++ % 2];
    costs.clear();
    for (const Job& job : forest.leaves()) {
      const double share = std::ldexp(1.0, -job.box.depth());
      costs.push_back(w[job.box.brick.index()] * share);
    }
    forest.set_estimates(costs);
    const double a = split_threshold(forest.total_estimate(), static_cast<int>(state.range(1)), 3, 0.0);
    benchmark::DoNotOptimize(forest.update(a, {0.3, 0.5, 0.8}, limits));
    jobs += forest.job_count();
  }
  state.counters["jobs_per_frame"] = static_cast<double>(jobs) / static_cast<double>(std::max<std::size_t>(frame, 1));
}
BENCHMARK(BM_JobForestFrame)->Args({3, 8})->Args({32, 1024})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace brickyard
