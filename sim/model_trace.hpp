#pragma once
// The analytic cost model (core/cost_model.hpp) evaluated for a whole camera path, as an in-memory Trace: for
// every frame, the cost of every job box the split rule can reach up to max_depth. The points of one experiment
// share it (sim/simulator.hpp CostCache, through ModelCosts below, which computes each frame once, when a point first
// needs it, and only as deep as that point needs).
//
// It gives what trace_box gives for each box (the same pixel blocks, ray directions, slab arithmetic and sample
// lattice, so the same numbers except where a ray crosses two cell planes at exactly the same t and grazes a box
// only there), but traces each ray once for all boxes instead of once per box: the planes of every reachable box
// cut the volume into a rectilinear grid of cells; a ray walks the cells it crosses (3D DDA) and adds, per cell,
// its lattice samples, one entry, and one crossing of the face it came through. A box's samples are the sum over
// its cells; its rays are the entries into its cells minus the crossings between two of its cells (a ray meets a
// box in one interval, so it enters it exactly once). Sums over boxes come from 3D prefix sums of integer counts.
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <string_view>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/cost_model.hpp"
#include "core/job_tree.hpp"
#include "core/trace.hpp"
#include "sim/cost_source.hpp"
#include "sim/scene_geometry.hpp"
#include "sim/trace_cost_source.hpp"

namespace brickyard {

// The scene (its fields are the scene's own), and what the model adds to it.
struct ModelTraceParams : SceneParams {
  CameraPathParams camera{};  // camera.volume must equal volume
  CostCoefficients coefficients{};
  int subsample{1};
  SplitLimits limits{};
};
// Whether two parameter sets give the same trace (every field compared exactly).
bool same_model(const ModelTraceParams& a, const ModelTraceParams& b);

// The cells that planes per axis cut the volume into, as a ray walks them (model_trace.cpp): per axis the planes
// ascending between a -inf and a +inf sentinel (so that a walk never needs a bounds check: the sentinels' t is +inf
// whichever way the ray goes), the cell count (real planes - 1) and, per voxel, the cell holding it (a first guess).
struct ModelCellGrid {
  std::array<std::vector<double>, 3> planes;
  std::array<std::int32_t, 3> cells{};
  std::array<std::vector<std::int32_t>, 3> cell_of;
};

// Every box the split rule can reach, and how one frame's costs of all of them are computed: the planes of every
// box cut the volume into cells; the rays add their counts per cell; 3D prefix sums give the boxes' sums.
class ModelBoxTracer {
 public:
  // Throws std::invalid_argument for parameters the model cannot use (see validate_config) or a camera path whose
  // volume is not the scene's.
  explicit ModelBoxTracer(const ModelTraceParams& params);

  // Per-thread accumulators for one frame, over the cell grid: integer counts (pixels × samples, pixels), so that
  // sums are exact and independent of the order the rays come in. Sized for one tracer.
  struct Scratch {
    explicit Scratch(const ModelBoxTracer& tracer);
    std::array<std::int64_t, 3> stride{};  // cell index = x + stride[1]·y + stride[2]·z
    std::vector<std::int64_t> samples, entries;
    std::array<std::vector<std::int64_t>, 3> crossings;  // [a][c]: crossings of c's low face on axis a
    std::vector<std::int64_t> prefix;                    // 5 prefix-sum grids of (cells + 1) per axis
    std::vector<std::int64_t> box_samples, box_rays;     // per trace box
  };

  [[nodiscard]] std::int32_t frames() const { return shape_.frames; }
  [[nodiscard]] const std::vector<CameraPose>& poses() const { return poses_; }
  // Header, boxes and brick offsets (cost_ms stays empty).
  [[nodiscard]] const Trace& shape() const { return shape_; }
  // Writes the frame's cost of every box, in shape().boxes order, to out[0 .. boxes). Const: several threads may
  // compute frames at once, each with its own scratch.
  void compute_frame(std::int32_t frame, Scratch& scratch, float* out) const;

 private:
  ModelTraceParams params_;
  Trace shape_;
  std::vector<CameraPose> poses_;
  ModelCellGrid grid_;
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

struct FreeCosts {
  void operator()(float* p) const { std::free(p); }
};
using CostStorage = std::unique_ptr<float[], FreeCosts>;

// Builds a model trace frame range by frame range, so that several threads can fill one trace: compute_frames on
// disjoint ranges may run concurrently. The header, boxes and camera path are set by the constructor; the costs live
// in storage of the builder's own.
class ModelTraceBuilder {
 public:
  // Throws as ModelBoxTracer.
  explicit ModelTraceBuilder(const ModelTraceParams& params);

  [[nodiscard]] std::int32_t frames() const { return tracer_.frames(); }
  [[nodiscard]] const std::vector<CameraPose>& poses() const { return tracer_.poses(); }
  // Fills frames [begin, end).
  void compute_frames(std::int32_t begin, std::int32_t end);
  // Header, boxes and brick offsets (cost_ms stays empty), and the costs; complete once every frame was computed.
  [[nodiscard]] const Trace& shape() const { return tracer_.shape(); }
  [[nodiscard]] CostTable costs() const { return {costs_.get(), frames(), shape().boxes.size()}; }
  // A complete Trace (a copy of the costs).
  [[nodiscard]] Trace trace() const;

 private:
  ModelBoxTracer tracer_;
  CostStorage costs_;
};

// Per frame, a table of `size` costs computed by the first caller that asks for it, then kept and shared; a caller
// that finds the frame being computed waits for it. Thread-safe. Contiguous tables live in one block reserved up
// front (in 2 MiB pages: only the pages of computed frames are ever touched), the others in one allocation per
// computed frame.
class FrameTables {
 public:
  FrameTables(std::size_t frames, std::size_t size, bool contiguous);
  // The frame's table, filled by compute(float* out) when nobody computed it yet.
  template <class Compute>
  const float* get(std::size_t frame, Compute&& compute);
  // The frame's table if it was computed, else null.
  [[nodiscard]] const float* find(std::size_t frame) const { return published_[frame].load(std::memory_order_acquire); }
  [[nodiscard]] std::int32_t computed() const;

 private:
  std::size_t size_;
  CostStorage block_;                                       // contiguous tables, else null
  std::unique_ptr<std::atomic<const float*>[]> published_;  // value-initialised: null
  mutable std::mutex mutex_;
  std::condition_variable done_;
  std::vector<std::unique_ptr<float[]>> owned_;  // under mutex_: the tables that are not contiguous
  std::vector<std::uint8_t> state_;              // under mutex_: per frame 0 not computed, 1 computing, 2 computed
};

template <class Compute>
const float* FrameTables::get(std::size_t frame, Compute&& compute) {
  if (const float* done = find(frame)) return done;
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return state_[frame] != 1; });
  if (state_[frame] == 2) return published_[frame].load(std::memory_order_relaxed);
  state_[frame] = 1;
  lock.unlock();
  std::unique_ptr<float[]> own;
  float* table = nullptr;
  try {
    if (block_) {
      table = block_.get() + frame * size_;
    } else {
      own = std::make_unique_for_overwrite<float[]>(size_);
      table = own.get();
    }
    compute(table);
  } catch (...) {
    lock.lock();
    state_[frame] = 0;
    done_.notify_all();
    throw;
  }
  lock.lock();
  if (own) owned_[frame] = std::move(own);
  published_[frame].store(table, std::memory_order_release);
  state_[frame] = 2;
  done_.notify_all();
  return table;
}

// The model's costs as the simulator needs them, each frame computed only when a point first needs it and only as
// deep as it needs. Whole bricks are all most frames ask for (every frame of a no-split point, and every frame
// where all estimates stay below the split threshold, e.g. every frame of the 128³-brick experiments): those
// come from a walk of the rays through the brick grid alone, bricks floats per frame. A frame that needs deeper
// boxes gets every reachable box from the full ModelBoxTracer (built on the first such frame), boxes floats; whole
// bricks are then read from there too. A model whose tracer and every box of every frame fit kEagerBytes (Table 1's
// 128 MB: 27 bricks of 235 boxes, 5000 frames) is small enough to compute whole, up front and on every thread that
// asks (compute_box_frames): that costs less than walking frames twice, once for whole bricks and once deeper.
//
// Bit-identical to ModelTraceBuilder for every box: a brick's counts from the brick-grid walk are the same integers
// as the sums over its cells. The fine walk crosses the brick planes at the very t the coarse one does (same planes,
// same arithmetic), in the same order (both order crossings by t, ties to the lowest axis), and starts in a cell of
// the brick the coarse walk starts in; a brick's samples telescope to ceil(t_out/step) - ceil(t_in/step) over each
// stay, its rays are the walk's entries into it either way. Every cost is then the same float of the same integers.
class ModelCosts {
 public:
  static constexpr std::size_t kEagerBytes = std::size_t{256} << 20;
  static constexpr std::size_t kTracerBytesPerBox = 80;  // its JobBox, plan, index slot and scratch sums

  // Throws as ModelBoxTracer. eager_bytes: the budget eager() compares with.
  explicit ModelCosts(const ModelTraceParams& params, std::size_t eager_bytes = kEagerBytes);

  [[nodiscard]] const ModelTraceParams& params() const { return params_; }
  // Whether the tracer and every box of every frame fit the budget (boxes estimated from brick 0's).
  [[nodiscard]] bool eager() const { return eager_; }
  // box_costs of frames [begin, end), on the calling thread with a scratch of its own. Thread-safe.
  void compute_box_frames(std::int32_t begin, std::int32_t end);
  [[nodiscard]] std::int32_t frames() const { return static_cast<std::int32_t>(poses_.size()); }
  [[nodiscard]] std::int32_t bricks() const { return bricks_; }
  [[nodiscard]] const std::vector<CameraPose>& poses() const { return poses_; }

  // The frame's cost of every brick, by brick id. Thread-safe.
  const float* brick_costs(std::int32_t frame);
  // The tracer of every reachable box and the index of its boxes, built on the first call. Thread-safe.
  const ModelBoxTracer& boxes();
  const BoxIndex& box_index();
  // The frame's cost of every reachable box, in boxes().shape().boxes order, computed with `scratch` (sized for
  // boxes()) when nobody did yet. Thread-safe.
  const float* box_costs(std::int32_t frame, ModelBoxTracer::Scratch& scratch);
  // box_costs of the frame if some caller computed them, else null. Thread-safe.
  [[nodiscard]] const float* computed_box_costs(std::int32_t frame) const;
  // Frames computed so far, per kind.
  [[nodiscard]] std::int32_t brick_frames_computed() const { return brick_tables_.computed(); }
  [[nodiscard]] std::int32_t box_frames_computed() const;

 private:
  void build_boxes();

  ModelTraceParams params_;
  std::vector<CameraPose> poses_;
  std::int32_t bricks_{0};
  bool eager_{false};
  ModelCellGrid brick_grid_;
  FrameTables brick_tables_;
  std::once_flag boxes_once_;
  std::atomic<bool> boxes_built_{false};
  std::unique_ptr<ModelBoxTracer> tracer_;
  std::unique_ptr<BoxIndex> index_;
  std::unique_ptr<FrameTables> box_tables_;
};

// The model's costs as a cost source. One per simulation (it owns the scratch its box frames are computed with);
// the costs must outlive it. A frame's whole bricks come from its box costs when the frame needs deeper boxes too
// (say so with expect_deeper_boxes after begin_frame) or when another point computed them already; else from the
// brick table.
class ModelCostSource final : public CostSource {
 public:
  explicit ModelCostSource(ModelCosts& costs) : costs_(&costs) {}
  // Throws std::invalid_argument for a frame the model does not have.
  void begin_frame(FrameIndex frame, const Camera& camera) override;
  // This frame will ask for a box below a whole brick: read whole bricks from the same box costs.
  void expect_deeper_boxes() { deeper_ = true; }
  // Throws std::invalid_argument naming the box when the model does not have it (deeper than max_depth, or not
  // reachable by the split rule).
  double job_cost_ms(const JobBox& job) override;
  [[nodiscard]] std::string_view name() const override { return "model"; }

 private:
  const float* frame_box_costs();

  ModelCosts* costs_;
  std::int32_t frame_{-1};
  bool deeper_{false};
  const float* brick_costs_{nullptr};  // this frame's, when whole bricks come from the brick table
  const float* box_costs_{nullptr};    // this frame's, once fetched
  const BoxIndex* index_{nullptr};     // the model's, once a box needed it
  const Trace* shape_{nullptr};
  std::unique_ptr<ModelBoxTracer::Scratch> scratch_;
};

// All frames on the calling thread.
Trace model_trace(const ModelTraceParams& params);

}  // namespace brickyard
