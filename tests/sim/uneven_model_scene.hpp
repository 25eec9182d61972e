#pragma once
// The small scene of the model tests (model_trace_test.cpp, model_costs_test.cpp), uneven on purpose: edge bricks,
// non-cubic boxes, an image that the subsample blocks do not divide.
#include <cstdint>

#include "sim/model_trace.hpp"

namespace brickyard {

inline ModelTraceParams uneven_model_params(int brick_size, int subsample, CostCoefficients k, int frames,
                                            std::uint64_t camera_seed = CameraPathParams{}.seed) {
  ModelTraceParams p;
  p.volume = {64, 48, 40};
  p.brick_size = brick_size;
  p.image_width = 40;
  p.image_height = 30;
  p.fov_y_deg = 40;
  p.step = 0.75;
  p.camera.volume = p.volume;
  p.camera.frames = frames;
  p.camera.seed = camera_seed;
  p.camera.max_distance = 1.5;
  p.coefficients = k;
  p.subsample = subsample;
  p.limits = {4, 3};
  return p;
}

}  // namespace brickyard
