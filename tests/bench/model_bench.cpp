// The analytic model's per-frame work: whole-brick costs from the walk of the brick grid (what every frame of a
// no-split point, and of the 128³-brick experiments, needs), against every reachable box of a frame.
#include <benchmark/benchmark.h>

#include "sim/model_trace.hpp"
#include "sim/scene.hpp"

namespace brickyard {
namespace {

// The experiments' scene (sim/scene.hpp defaults, subsample 32) with `volume`³ voxels in `brick`³ bricks.
ModelTraceParams scene_params(std::int64_t volume, std::int64_t brick, int frames) {
  const SimConfig c;
  ModelTraceParams p;
  p.volume = {volume, volume, volume};
  p.brick_size = brick;
  p.image_width = c.scene.image_width;
  p.image_height = c.scene.image_height;
  p.fov_y_deg = c.scene.fov_y_deg;
  p.step = c.scene.step;
  p.camera = c.camera;
  p.camera.volume = p.volume;
  p.camera.frames = frames;
  p.coefficients = c.costs.coefficients;
  p.subsample = c.costs.subsample;
  p.limits = c.policy.limits;
  return p;
}

// Frames of whole-brick costs per second: Table 1's 27 bricks (352³) and the scale experiment's 32768 (128³ in 4096³).
void BM_ModelBrickFrames(benchmark::State& state) {
  const ModelTraceParams p = scene_params(state.range(0), state.range(1), 100);
  std::int32_t f = 0;
  for (auto _ : state) {
    ModelCosts costs(p, 0);  // fresh, so that every frame is computed
    for (f = 0; f < costs.frames(); ++f) benchmark::DoNotOptimize(costs.brick_costs(f));
  }
  state.SetItemsProcessed(state.iterations() * f);
}
BENCHMARK(BM_ModelBrickFrames)->Args({1024, 352})->Args({4096, 128})->Unit(benchmark::kMillisecond);

// Frames of every reachable box per second, Table 1's scene (27 bricks of 235 boxes).
void BM_ModelBoxFrames(benchmark::State& state) {
  const ModelTraceParams p = scene_params(1024, 352, 100);
  std::int32_t f = 0;
  for (auto _ : state) {
    ModelCosts costs(p, 0);
    ModelBoxTracer::Scratch scratch(costs.boxes());
    for (f = 0; f < costs.frames(); ++f) benchmark::DoNotOptimize(costs.box_costs(f, scratch));
  }
  state.SetItemsProcessed(state.iterations() * f);
}
BENCHMARK(BM_ModelBoxFrames)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace brickyard
