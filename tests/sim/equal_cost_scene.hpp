#pragma once
// A hand-built trace scene whose every brick costs the same in every frame (sim and experiments tests).
#include <string>

#include "core/trace.hpp"
#include "sim/scene.hpp"
#include "tests/support/trace_fixture.hpp"

namespace brickyard {

// A scene of `bricks` bricks of 16³ in a row, every whole brick costing `cost_ms` in every frame of a hand-built
// trace (depth 0: nothing splits), on `devices` devices that each hold every brick.
inline SimConfig equal_cost_scene(int bricks, int devices, int frames, float cost_ms, const std::string& name) {
  SimConfig c;
  c.scene.volume = {16 * bricks, 16, 16};
  c.scene.brick_size = 16;
  c.scene.image_width = 8;
  c.scene.image_height = 8;
  c.camera.frames = frames;
  c.cluster.devices = devices;
  c.cluster.memory_mib = {1};  // 18³ × 2 bytes = 11664 bytes a brick: everyone holds everything
  c.cluster.reserve_mib = 0;
  c.costs.source = CostSourceKind::trace;
  c.costs.trace_path = write_test_trace(
      hand_built_trace(c, frames, 0, [&](std::int32_t, const JobBox&) { return cost_ms; }), "hard_" + name);
  return c;
}

}  // namespace brickyard
