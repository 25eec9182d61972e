#pragma once
// A hand-built trace scene whose every brick costs the same in every frame (sim and experiments tests).
#include <gtest/gtest.h>

#include <string>

#include "core/trace.hpp"
#include "sim/scene.hpp"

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
  Trace t;
  t.header.gpu = "hand-built";
  t.header.volume = c.scene.volume;
  t.header.voxel_bytes = c.scene.voxel_bytes;
  t.header.brick_size = c.scene.brick_size;
  t.header.image_width = c.scene.image_width;
  t.header.image_height = c.scene.image_height;
  t.header.fov_y_deg = c.scene.fov_y_deg;
  t.header.step = c.scene.step;
  t.header.camera = c.camera;
  t.header.camera.volume = c.scene.volume;
  t.header.max_depth = 0;
  t.header.limits = c.policy.limits;
  t.brick_offset = {0};
  for (int b = 0; b < bricks; ++b) {
    t.boxes.push_back(JobBox{BrickId(b), {0, 0, 0}, {0, 0, 0}});
    t.brick_offset.push_back(b + 1);
  }
  t.frames = frames;
  t.cost_ms.assign(static_cast<std::size_t>(frames * bricks), cost_ms);
  c.costs.trace_path = testing::TempDir() + "brickyard_hard_" + name + ".trace";
  write_trace(c.costs.trace_path, t);
  return c;
}

}  // namespace brickyard
