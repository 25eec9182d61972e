#pragma once
// The analytic cost model as a cost source: every job's cost from the rays and samples its box costs.
#include "core/brick_grid.hpp"
#include "core/cost_model.hpp"
#include "sim/cost_source.hpp"

namespace brickyard {

struct ModelCostParams {
  CostCoefficients coefficients;
  double step{1.0};    // ray step in voxels
  int subsample{8};    // trace every subsample-th pixel per axis
};

class ModelCostSource final : public CostSource {
 public:
  ModelCostSource(const BrickGrid& grid, ModelCostParams params) : grid_(&grid), params_(params) {}
  void begin_frame(FrameIndex, const Camera& camera) override { camera_ = camera; }
  double job_cost_ms(const JobBox& job) override;
  [[nodiscard]] std::string_view name() const override { return "model"; }

 private:
  const BrickGrid* grid_;
  ModelCostParams params_;
  Camera camera_{};
};

}  // namespace brickyard
