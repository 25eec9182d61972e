#include "tests/support/trace_fixture.hpp"

#include <gtest/gtest.h>

#include "tests/support/temp_path.hpp"

namespace brickyard {

TraceHeader hand_built_header(const SimConfig& c, std::int32_t frames, int max_depth) {
  TraceHeader h;
  h.gpu = "hand-built";
  set_scene(h, c.scene);
  h.camera = c.camera;
  h.camera.volume = c.scene.volume;
  h.camera.frames = frames;
  h.max_depth = max_depth;
  h.limits = c.policy.limits;
  return h;
}

Trace hand_built_trace(const SimConfig& c, std::int32_t frames, int max_depth, const HandBuiltCost& cost) {
  Trace t;
  t.header = hand_built_header(c, frames, max_depth);
  const BrickGrid grid(c.scene.volume, c.scene.brick_size);
  t.brick_offset = {0};
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    for (const JobBox& j : reachable_boxes(grid, BrickId(b), max_depth, c.policy.limits)) t.boxes.push_back(j);
    t.brick_offset.push_back(static_cast<std::int32_t>(t.boxes.size()));
  }
  t.frames = frames;
  for (std::int32_t f = 0; f < frames; ++f) {
    for (const JobBox& j : t.boxes) t.cost_ms.push_back(cost(f, j));
  }
  return t;
}

std::string write_test_trace(const Trace& t, const std::string& name) {
  const std::string path = test::unique_temp_path("brickyard_" + name + ".trace").string();
  write_trace(path, t);
  return path;
}

SimConfig two_brick_trace_scene(int devices, std::int64_t memory_mib) {
  SimConfig c;
  c.scene.volume = {128, 64, 64};
  c.scene.brick_size = 64;
  c.scene.image_width = 16;
  c.scene.image_height = 16;
  c.camera.frames = 3;
  c.cluster.devices = devices;
  c.cluster.memory_mib = {memory_mib};
  c.cluster.reserve_mib = 0;
  c.costs.source = CostSourceKind::trace;
  return c;
}

}  // namespace brickyard
