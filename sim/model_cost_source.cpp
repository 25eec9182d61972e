#include "sim/model_cost_source.hpp"

namespace brickyard {

double ModelCostSource::job_cost_ms(const JobBox& job) {
  const Box3 box = to_world(job_voxels(*grid_, job));
  return job_cost(params_.coefficients, trace_box(camera_, box, params_.step, params_.subsample));
}

}  // namespace brickyard
