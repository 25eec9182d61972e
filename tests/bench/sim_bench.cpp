// The simulator's speed: the whole of Table 1 (12 points × 5000 frames on the paper's setup, one CostCache, points on
// two threads as `brickyard run` does) and the event rate of a large cluster with the network effects on.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <atomic>
#include <thread>
#include <vector>

#include "core/rng.hpp"
#include "sim/frame_engine.hpp"
#include "sim/simulator.hpp"

namespace brickyard {
namespace {

std::vector<SimConfig> table1_points() {
  std::vector<SimConfig> points;
  for (const int devices : {8, 4}) {
    for (const PolicyVariant v :
         {PolicyVariant::standard, PolicyVariant::cluster, PolicyVariant::no_redundancy,
          PolicyVariant::cluster_no_redundancy, PolicyVariant::no_split, PolicyVariant::cluster_no_split}) {
      SimConfig c;  // the defaults are the paper's setup (sim/scene.hpp), with the paper's GPU
      use_cost_model(c, CostModelPreset::gtx285);
      c.cluster.devices = devices;
      c.policy.variant = v;
      points.push_back(c);
    }
  }
  return points;
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

// Wall time of the whole experiment, the model's costs included (a fresh cache each iteration). peak_rss_mib is the
// process's peak so far: run this benchmark alone (--benchmark_filter=BM_Table1) for the Table 1 run's own peak.
void BM_Table1(benchmark::State& state) {
  const std::vector<SimConfig> points = table1_points();
  const auto threads = static_cast<std::size_t>(state.range(0));
  std::int64_t events = 0;
  for (auto _ : state) {
    CostCache cache;
    std::atomic<std::size_t> next{0};
    std::vector<RunResult> results(points.size());
    const auto worker = [&] {
      RunOptions o;
      for (std::size_t i = next++; i < points.size(); i = next++) results[i] = simulate(points[i], o, &cache);
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    for (const RunResult& r : results) events += r.metrics.events;
    benchmark::DoNotOptimize(results.data());
  }
  state.counters["frames"] = static_cast<double>(points.size()) * points.front().camera.frames;
  state.counters["events"] = static_cast<double>(events) / static_cast<double>(state.iterations());
  state.counters["peak_rss_mib"] = peak_rss_mib();
}
BENCHMARK(BM_Table1)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// 64 devices, 4096 bricks (64³ bricks in 1024³, about 3 copies each), image transfer, compositing and timing
// broadcast on. Counts events per second of the frame loop (the distribution and the model's costs, built before the
// first frame, are not in the rate).
void BM_SimEvents(benchmark::State& state) {
  SimConfig c;
  use_cost_model(c, CostModelPreset::gtx285);  // the jobs and splits the README's event rates were measured with
  c.scene.brick_size = 64;
  c.cluster.devices = 64;
  c.cluster.memory_mib = {110};  // 200 bricks of 66³ × 2 bytes each: 12800 slots for 4096 bricks
  c.cluster.reserve_mib = 0;
  c.policy.limits.max_depth = 3;
  c.camera.frames = static_cast<int>(state.range(0));
  c.effects.image_transfer = ImageTransferEffect{};
  c.effects.compositing = CompositingEffect{};
  c.effects.timing_broadcast = TimingBroadcastEffect{};
  CostCache cache;
  RunOptions o;
  o.keep_frames = false;
  (void)simulate(c, o, &cache);  // builds the costs
  std::int64_t events = 0;
  double loop_s = 0;
  for (auto _ : state) {
    const RunResult r = simulate(c, o, &cache);
    events += r.metrics.events;
    loop_s += r.metrics.sim_wall_s - r.metrics.setup_wall_s;
  }
  state.counters["events_per_frame"] =
      static_cast<double>(events) / static_cast<double>(state.iterations()) / static_cast<double>(c.camera.frames);
  state.counters["events_per_s"] = static_cast<double>(events) / loop_s;
}
BENCHMARK(BM_SimEvents)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// The engine alone on one frame of the BM_SimEvents scene's size: 64 devices, 4096 jobs of 0.1–2 ms with sub-images
// of 1–40 thousand pixels, image transfer into device 0, compositing and timing broadcast on.
void BM_FrameEngine(benchmark::State& state) {
  const int devices = static_cast<int>(state.range(0));
  const int jobs = static_cast<int>(state.range(1));
  EngineParams e;
  e.devices = devices;
  e.image_transfer = true;
  e.bytes_per_pixel = 16;
  e.compositing = true;
  e.ns_per_pixel_layer = 0.4;
  e.timing_broadcast = true;
  e.bytes_per_job = 16;
  e.latency = SimTime::from_ns(50'000);
  e.bytes_per_ns = 100.0 / 8;  // 100 Gb/s: the sub-images of 4096 jobs do not fit through 1 Gb/s in a frame
  FramePlan plan;
  Rng rng(1);
  for (int d = 0; d < devices; ++d) {
    plan.device_offset.push_back(static_cast<std::int32_t>(plan.jobs.size()));
    for (int j = d; j < jobs; j += devices) {
      plan.jobs.push_back(
          FrameJob{SimTime::from_ms(rng.uniform(0.1, 2.0)), static_cast<std::int64_t>(rng.uniform(1000, 40000)), -1});
    }
  }
  plan.device_offset.push_back(static_cast<std::int32_t>(plan.jobs.size()));
  FrameEngine engine(e);
  std::int64_t events = 0;
  for (auto _ : state) events += engine.run(plan).events;
  state.counters["events_per_frame"] = static_cast<double>(events) / static_cast<double>(state.iterations());
  state.counters["events_per_s"] = benchmark::Counter(static_cast<double>(events), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FrameEngine)->Args({64, 4096})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace brickyard
