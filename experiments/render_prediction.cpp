#include "experiments/render_prediction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/simulator.hpp"
#include "sim/trace_cost_source.hpp"

namespace brickyard {

Trace measured_trace(const SimConfig& config, std::span<const MeasuredFrame> frames) {
  const BrickGrid grid(config.scene.volume, config.scene.brick_size);
  Trace t;
  TraceHeader& h = t.header;
  h.renderer = "brickyard render: measured job times";
  set_scene(h, config.scene);
  h.camera = config.camera;
  h.camera.volume = config.scene.volume;
  h.camera.frames = static_cast<int>(frames.size());
  h.max_depth = config.policy.limits.max_depth;
  h.limits = config.policy.limits;
  t.brick_offset.push_back(0);
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    const std::vector<JobBox> boxes = reachable_boxes(grid, BrickId(b), h.max_depth, h.limits);
    t.boxes.insert(t.boxes.end(), boxes.begin(), boxes.end());
    t.brick_offset.push_back(static_cast<std::int32_t>(t.boxes.size()));
  }
  t.frames = static_cast<std::int32_t>(frames.size());
  t.cost_ms.assign(frames.size() * t.boxes.size(), 0.0f);
  const BoxIndex index(t);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const MeasuredFrame& m = frames[f];
    if (m.boxes.size() != m.ms.size()) throw std::invalid_argument("measured_trace: one time per job expected");
    for (std::size_t j = 0; j < m.boxes.size(); ++j) {
      const std::int32_t at = index.find(m.boxes[j]);
      if (at < 0) throw std::invalid_argument("measured_trace: " + describe(m.boxes[j]) + " is not reachable");
      if (!(m.ms[j] >= 0) || !std::isfinite(m.ms[j])) {
        throw std::invalid_argument("measured_trace: frame " + std::to_string(f) + ": " + describe(m.boxes[j]) +
                                    " has time " + std::to_string(m.ms[j]));
      }
      t.cost_ms[f * t.boxes.size() + static_cast<std::size_t>(at)] = m.ms[j];
    }
  }
  return t;
}

SimConfig prediction_config(const SimConfig& config, std::int32_t frames, const MeasuredEffects& effects,
                            const std::string& trace_name) {
  SimConfig c = config;
  c.camera.frames = frames;
  c.costs.source = CostSourceKind::trace;
  c.costs.trace_path = trace_name;
  c.effects = EffectsParams{};
  // The scheduler's own time, as this process takes for the same call (the real ranks each run it once per frame).
  c.effects.scheduler_time = SchedulerTimeEffect{.measured = true};
  c.effects.compositing = CompositingEffect{effects.ns_per_pixel_layer};
  if (effects.network_effects) {
    c.cluster.network = effects.network;
    c.effects.image_transfer = ImageTransferEffect{effects.bytes_per_pixel, effects.compositor};
    c.effects.timing_broadcast = TimingBroadcastEffect{effects.bytes_per_job};
  }
  return c;
}

RunResult predict(const SimConfig& config, std::span<const MeasuredFrame> frames, const MeasuredEffects& effects) {
  const std::string name = "(measured by brickyard render)";
  CostCache cache;
  cache.add_trace(name, measured_trace(config, frames));
  return simulate(prediction_config(config, static_cast<std::int32_t>(frames.size()), effects, name), {}, &cache);
}

}  // namespace brickyard
