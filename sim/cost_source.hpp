#pragma once
// Where job render costs come from: the analytic model (default) or a measured trace.
#include <string_view>

#include "core/camera.hpp"
#include "core/ids.hpp"
#include "core/job_tree.hpp"

namespace brickyard {

class CostSource {
 public:
  virtual ~CostSource() = default;
  // Called once per frame, before any job_cost_ms of that frame.
  virtual void begin_frame(FrameIndex frame, const Camera& camera) = 0;
  // Render time of the job in milliseconds on a device of speed 1.
  virtual double job_cost_ms(const JobBox& job) = 0;
  [[nodiscard]] virtual std::string_view name() const = 0;
};

}  // namespace brickyard
