#pragma once
// The cost rungs beside the ray-counted model (sim/model_trace.hpp), cheapest to richest:
//   closed_form  no rays: a box's rays and samples from its projected area and its depth along the view
//                (core/cost_model.hpp estimate_box), its longest ray the chord through its centre along the view;
//   content      rays through a coarse opacity grid of the volume and transfer function the trace was measured on:
//                each ray's samples inside a box stop where the raycaster's early ray termination stops them.
// Both cost α·samples + β·rays + γ + δ·longest (core/cost_model.hpp job_cost). The δ term is the GPU's critical path:
// a job too small to fill the chip takes as long as its longest ray, which a sum over samples cannot see (on the
// committed H100 trace it is what brings the per-job error from about 11% to 4%, experiments/README.md).
// The raycaster (gpu/render.hpp) terminates a ray when the opacity accumulated INSIDE ITS JOB reaches the
// threshold: a job cannot know what lies in front of it, and the raycaster has no empty-space skipping (every
// sample of empty space is taken). The content rung models exactly that: opacity accumulates from the box's own
// entry point, never from the bricks in front, and empty cells cost their samples.
//
// Both compute every box the split rule can reach up to limits.max_depth, one frame at a time, when a point first
// needs the frame, shared by all points of an experiment (sim/simulator.hpp CostCache).
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/cost_model.hpp"
#include "core/job_tree.hpp"
#include "core/trace.hpp"
#include "sim/cost_source.hpp"
#include "sim/model_trace.hpp"
#include "sim/scene_geometry.hpp"
#include "sim/trace_cost_source.hpp"

namespace brickyard {

// The volume and transfer function a content rung integrates, as plain functions (experiments/ builds them from a
// trace header's volume_source and transfer_function; sim/ knows neither generators nor files).
struct ContentVolume {
  std::string key;  // names volume, transfer function and termination alike: the cache's key
  Extent3 extent{};
  // The value in [0, 1] of voxel (i, j, k) as the raycaster samples it (quantised like the texture). Thread-safe.
  std::function<double(std::int64_t, std::int64_t, std::int64_t)> value;
  // Opacity of one sample at the scene's ray step over values [0, 1] (entry e at value e / (size − 1)), linearly
  // interpolated: the transfer function's opacity channel as the raycaster looks it up.
  std::vector<double> opacity;
  double ert_opacity{1.0};  // the raycaster's early ray termination (≥ 1: none)
};

// Per cell of `cell`³ voxels, the mean extinction per voxel of path, −ln(1 − α(value))/step, over samples³ voxels
// spread evenly over the cell (at voxel centres): the voxels' opacities combine along a ray as a product of
// (1 − α), so the mean extinction is what a ray crossing the cell sees on average. Built from value() directly, a
// cell at a time (never the whole volume), on up to `threads` threads (the cells are independent: the result does
// not depend on the thread count).
class OpacityGrid {
 public:
  // Throws std::invalid_argument for cell < 1, samples < 1, samples > cell, an empty opacity table or step ≤ 0.
  OpacityGrid(const ContentVolume& volume, int cell, int samples, double step, int threads);
  [[nodiscard]] int cell() const { return cell_; }
  [[nodiscard]] const std::array<std::int32_t, 3>& cells() const { return cells_; }
  [[nodiscard]] float extinction(std::int32_t x, std::int32_t y, std::int32_t z) const {
    return sigma_[static_cast<std::size_t>(x + cells_[0] * (y + static_cast<std::int64_t>(cells_[1]) * z))];
  }
  [[nodiscard]] Extent3 extent() const { return extent_; }
  [[nodiscard]] double build_wall_s() const { return build_wall_s_; }

 private:
  Extent3 extent_;
  int cell_;
  std::array<std::int32_t, 3> cells_{};
  std::vector<float> sigma_;
  double build_wall_s_{0};
};

// The optical depth −ln T at which the raycaster stops a ray: −ln(1 − ert_opacity), +inf without termination.
double termination_depth(double ert_opacity);

// Rays (one per subsample² block of pixels, as trace_box) through a grid: per box, the pixels whose ray hits it,
// the samples they take before the box's own accumulated opacity reaches termination_depth, and the samples of the
// longest of them. Every sample of the box's lattice range counts when the grid is null or there is no termination.
void trace_boxes_content(const Camera& cam, std::span<const Box3> boxes, double step, int subsample,
                         const OpacityGrid* grid, double stop_depth, std::span<RayStats> out);

enum class RungKind { closed_form, content };

// The scene (its fields are the scene's own; voxel_bytes is not used), and what a rung adds to it.
struct RungParams : SceneParams {
  RungKind kind{RungKind::closed_form};
  CameraPathParams camera{};  // camera.volume must equal volume
  CostCoefficients coefficients{};
  SplitLimits limits{};
  // content only:
  int subsample{32};
  std::shared_ptr<const OpacityGrid> grid{};
  double stop_depth{0};
};

// The rays and samples of every box of `boxes` for one camera, as the rung counts them.
void rung_features(const RungParams& params, const Camera& cam, std::span<const Box3> boxes, std::span<RayStats> out);

// A rung's costs for a camera path: the boxes of reachable_boxes per brick (as a trace lists them), every frame's
// costs computed when first asked for. Thread-safe.
class RungCosts {
 public:
  // Throws std::invalid_argument for a camera path whose volume is not the scene's, or a content rung without grid.
  explicit RungCosts(const RungParams& params);
  [[nodiscard]] const RungParams& params() const { return params_; }
  [[nodiscard]] const std::vector<CameraPose>& poses() const { return poses_; }
  [[nodiscard]] const Trace& shape() const { return shape_; }
  [[nodiscard]] const BoxIndex& index() const { return *index_; }
  // The frame's cost of every box, in shape().boxes order.
  const float* frame_costs(std::int32_t frame);
  [[nodiscard]] std::int32_t frames_computed() const { return tables_->computed(); }

 private:
  RungParams params_;
  std::vector<CameraPose> poses_;
  Trace shape_;
  std::vector<Box3> world_;
  std::unique_ptr<BoxIndex> index_;
  std::unique_ptr<FrameTables> tables_;
};

class RungCostSource final : public CostSource {
 public:
  explicit RungCostSource(RungCosts& costs) : costs_(&costs) {}
  // Throws std::invalid_argument for a frame the path does not have.
  void begin_frame(FrameIndex frame, const Camera& camera) override;
  // Throws std::invalid_argument naming a box the rung does not have (deeper than max_depth).
  double job_cost_ms(const JobBox& job) override;
  [[nodiscard]] std::string_view name() const override {
    return costs_->params().kind == RungKind::closed_form ? "closed_form" : "content";
  }

 private:
  RungCosts* costs_;
  const float* frame_costs_{nullptr};
};

}  // namespace brickyard
