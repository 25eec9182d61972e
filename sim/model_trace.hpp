#pragma once
// The analytic cost model (core/cost_model.hpp) evaluated once for a whole camera path, as an in-memory Trace: for
// every frame, the cost of every job box the split rule can reach up to max_depth. The points of one experiment
// share it (sim/simulator.hpp CostCache), so no point traces a ray.
//
// It gives what trace_box gives for each box (the same pixel blocks, ray directions, slab arithmetic and sample
// lattice, so the same numbers except where a ray crosses two cell planes at exactly the same t and grazes a box
// only there), but traces each ray once for all boxes instead of once per box: the planes of every reachable box
// cut the volume into a rectilinear grid of cells; a ray walks the cells it crosses (3D DDA) and adds, per cell,
// its lattice samples, one entry, and one crossing of the face it came through. A box's samples are the sum over
// its cells; its rays are the entries into its cells minus the crossings between two of its cells (a ray meets a
// box in one interval, so it enters it exactly once). Sums over boxes come from 3D prefix sums of integer counts.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/cost_model.hpp"
#include "core/job_tree.hpp"
#include "core/trace.hpp"
#include "sim/trace_cost_source.hpp"

namespace brickyard {

struct ModelTraceParams {
  Extent3 volume{1024, 1024, 1024};
  std::int64_t brick_size{352};
  int voxel_bytes{2};
  int image_width{1024};
  int image_height{1024};
  double fov_y_deg{30};
  double step{1.0};
  CameraPathParams camera;  // camera.volume must equal volume
  CostCoefficients coefficients;
  int subsample{1};
  SplitLimits limits;
};
// Whether two parameter sets give the same trace (every field compared exactly).
bool same_model(const ModelTraceParams& a, const ModelTraceParams& b);

// Builds a model trace frame range by frame range, so that several threads can fill one trace: compute_frames on
// disjoint ranges may run concurrently. The header, boxes and camera path are set by the constructor; the costs live
// in storage of the builder's own.
class ModelTraceBuilder {
 public:
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };

  // Throws std::invalid_argument for parameters the model cannot use (see validate_config) or a camera path whose
  // volume is not the scene's.
  explicit ModelTraceBuilder(const ModelTraceParams& params);

  [[nodiscard]] std::int32_t frames() const { return shape_.frames; }
  [[nodiscard]] const std::vector<CameraPose>& poses() const { return poses_; }
  // Fills frames [begin, end).
  void compute_frames(std::int32_t begin, std::int32_t end);
  // Header, boxes and brick offsets (cost_ms stays empty), and the costs; complete once every frame was computed.
  [[nodiscard]] const Trace& shape() const { return shape_; }
  [[nodiscard]] CostTable costs() const { return {costs_.get(), shape_.frames, shape_.boxes.size()}; }
  // A complete Trace (a copy of the costs).
  [[nodiscard]] Trace trace() const;

 private:
  struct Scratch;
  void compute_frame(std::int32_t frame, Scratch& scratch);
  void trace_ray(Vec3 eye, Vec3 dir, std::int64_t weight, Scratch& s) const;

  ModelTraceParams params_;
  Trace shape_;
  std::unique_ptr<float[], Free> costs_;
  std::vector<CameraPose> poses_;
  // Per axis: every reachable box's boundaries, ascending, between a -inf and a +inf sentinel (so that a walk
  // never needs a bounds check: the sentinels' t is +inf whichever way the ray goes).
  std::array<std::vector<double>, 3> planes_;
  std::array<std::int32_t, 3> cells_{};               // cells per axis = real planes - 1
  std::array<std::vector<std::int32_t>, 3> cell_of_;  // per axis, per voxel: the cell holding it (a first guess)
  // How a box's sums are formed. A box whose two halves (along `axis`) are in the trace is their sum, less the rays
  // that cross from one half to the other (the crossings of the halves' shared face, cell plane `mid`); any other
  // box is summed over its cells.
  struct BoxPlan {
    std::array<std::int32_t, 3> lo, hi;  // [lo, hi) in cells per axis
    std::int32_t half0{-1}, half1{-1};   // trace boxes, or -1
    std::int32_t axis{0}, mid{0};
  };
  std::vector<BoxPlan> plans_;  // per trace box
};

// All frames on the calling thread.
Trace model_trace(const ModelTraceParams& params);

}  // namespace brickyard
