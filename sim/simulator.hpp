#pragma once
// Entry point of the simulator: one point (SimConfig) → RunResult.
#include <memory>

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

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Throws std::invalid_argument naming the field for an inconsistent configuration (e.g. a speed list whose length is
// not the device count, a memory too small for one brick, a trace that does not match the scene).
RunResult simulate(const SimConfig& config, const RunOptions& options = {}, CostCache* cache = nullptr);

}  // namespace brickyard
