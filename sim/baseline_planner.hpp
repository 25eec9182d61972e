#pragma once
// The frame plans of the baselines (core/baseline.hpp): who holds which brick, and per frame which device renders
// which brick or share of one, in the FrameEngine's terms. simulate() runs them on the same costs, memory, network
// and effects as the paper's scheme.
#include <cstdint>
#include <vector>

#include "core/baseline.hpp"
#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/distribution.hpp"
#include "sim/cost_source.hpp"
#include "sim/frame_engine.hpp"

namespace brickyard {

struct BaselineSetup {
  BaselineKind kind{BaselineKind::round_robin};
  std::vector<int> capacity;   // bricks per device
  std::vector<double> speeds;  // empty: all 1 (only with the device_speeds effect)
  double damping{0.5};         // equalizer
  std::uint64_t seed{1};       // random
  Distribution redundant;      // replicated: the holders (the paper's distribution)
};

class BaselinePlanner {
 public:
  BaselinePlanner(const BrickGrid& grid, int voxel_bytes, BaselineSetup setup);

  // The holders at the start (for lpt they change from frame to frame).
  [[nodiscard]] const Distribution& distribution() const { return start_; }

  // This frame's plan (start left at zero). Jobs that wait for a migrated brick come last on their device.
  void plan(const Camera& camera, double pixel_scale, CostSource& source, bool footprints, FramePlan& plan);
  // What the policy learns from the frame just simulated: the measured costs (lpt) or the device times (equalizer).
  void observe(const FrameOutcome& outcome);

  // Decisions the policy made this frame, for the scheduler_time model: bricks placed (lpt), bounds cut
  // (equalizer), none for a fixed assignment.
  [[nodiscard]] std::int64_t decisions() const { return decisions_; }
  [[nodiscard]] std::int32_t bricks_moved() const { return moved_; }

 private:
  void add_job(std::int32_t device, double cost_ms, double pixels, std::int32_t upload);

  const BrickGrid& grid_;
  int voxel_bytes_;
  BaselineSetup setup_;
  int devices_;
  Distribution start_;
  std::vector<std::vector<DeviceId>> holders_;  // replicated
  std::vector<DeviceId> owner_;                 // static kinds and lpt
  std::vector<double> estimate_;                // lpt: last frame's costs per brick
  EqualizerWindows windows_;
  std::vector<double> bounds_;  // equalizer
  std::vector<double> cost_, pixels_;
  std::vector<std::vector<FrameJob>> per_device_;
  std::int64_t decisions_{0};
  std::int32_t moved_{0};
};

}  // namespace brickyard
