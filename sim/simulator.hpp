#pragma once
// Entry point of the simulator: one point (SimConfig) → RunResult.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/trace.hpp"
#include "sim/model_trace.hpp"
#include "sim/scene.hpp"

namespace brickyard {

// Job costs that several points of one experiment can share (same volume, bricks, image, camera path and cost
// parameters): built on first use, then only read. One CostCache per experiment, owned by the caller and passed to
// every point; safe to use from several threads at once. Passing none gives the same results, only slower.
class CostCache {
 public:
  CostCache();
  ~CostCache();
  CostCache(const CostCache&) = delete;
  CostCache& operator=(const CostCache&) = delete;

  // Registers a trace held in memory under `name`: a point whose costs.trace is `name` replays it, checked against
  // the point like a file, without reading one (a prediction from costs measured in the same process). Throws
  // std::invalid_argument when `name` is registered already or the trace's boxes are not indexable.
  void add_trace(const std::string& name, Trace trace);

  // Drops the analytic model's costs computed so far, to bound memory between the camera paths of a run (a later
  // point that needs them computes them again); distributions and traces stay. Not while a point runs.
  void release_models();

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Where a recorded trace does not fit a point: the configuration key, what the trace has, what the point has.
struct TraceMismatch {
  std::string key, trace_value, value;
};
// The first key in which the scene and camera path of a point differ from those a trace (its header and frame
// count) was captured for; nullopt when the trace fits.
std::optional<TraceMismatch> trace_mismatch(const TraceHeader& trace, std::int32_t trace_frames, const SimConfig& c);

// What the analytic model computes a point's costs from (its scene, camera path, cost coefficients and split limits):
// model_trace of it is the trace those costs form.
ModelTraceParams model_trace_params(const SimConfig& config);

// The distribution a point asks for (Listing 1 and 2): its policy's variant, its seed, and each device's capacity in
// bricks from its memory, the reserve and the largest brick. brickyard render distributes with it too.
DistributionParams distribution_params(const SimConfig& config);

// Throws std::invalid_argument naming the field for an inconsistent configuration (e.g. a speed list whose length is
// not the device count, a memory too small for one brick, a trace that does not match the scene).
RunResult simulate(const SimConfig& config, const RunOptions& options = {}, CostCache* cache = nullptr);

}  // namespace brickyard
