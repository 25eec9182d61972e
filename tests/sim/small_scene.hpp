#pragma once
// The small scene the simulator tests share: 27 bricks of 32³ in 96³, a 48² image, 4 devices holding 13 bricks
// each, 12 frames: small enough for a few ms per run.
#include "sim/scene.hpp"

namespace brickyard {

inline SimConfig small_scene() {
  SimConfig c;
  c.scene.volume = {96, 96, 96};
  c.scene.brick_size = 32;
  c.scene.image_width = 48;
  c.scene.image_height = 48;
  c.cluster.devices = 4;
  c.cluster.memory_mib = {1};
  c.cluster.reserve_mib = 0;
  c.camera.frames = 12;
  c.costs.subsample = 2;
  c.policy.r_ms = 0.0005;  // the small scene's jobs cost a few µs: let them split
  c.policy.limits.min_edge = 4;
  c.costs.coefficients = {1e-6, 1e-5, 1e-4};
  return c;
}

}  // namespace brickyard
