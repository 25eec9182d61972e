#pragma once
// Job costs looked up in a trace: one measured on the GPU (core/trace.hpp read_trace) or the analytic model's
// in-memory one (sim/model_trace.hpp). Estimates are not the source's business: the frame loop feeds each frame's
// looked-up costs back as the next frame's estimates, as the paper does with measured times.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/trace.hpp"
#include "sim/cost_source.hpp"

namespace brickyard {

// Per-frame costs of a trace's boxes, frame-major: costs[frame · boxes + box]. A view: a recorded Trace's cost_ms, or
// the analytic model's own storage (sim/model_trace.hpp).
struct CostTable {
  const float* costs{nullptr};
  std::int32_t frames{0};
  std::size_t boxes{0};
};
inline CostTable cost_table(const Trace& t) { return {t.cost_ms.data(), t.frames, t.boxes.size()}; }

// "brick 5, levels (1,0,0), indices (1,0,0)": how errors name a job box.
std::string describe(const JobBox& box);

// Constant-time lookup of a trace's boxes by identity: per brick, per level vector present, one slot per index.
class BoxIndex {
 public:
  // Throws std::invalid_argument for a trace whose boxes are not grouped by brick as brick_offset says, or that
  // lists a box twice.
  explicit BoxIndex(const Trace& trace);
  // The box's position in trace.boxes, or -1 when the trace does not have it.
  [[nodiscard]] std::int32_t find(const JobBox& box) const;

 private:
  static std::uint32_t level_key(const JobBox& b) { return b.level[0] | (b.level[1] << 8) | (b.level[2] << 16); }
  struct LevelSlots {
    std::uint32_t level;  // level_key
    std::int64_t base;    // slots_[base + ix + (iy << lx) + (iz << (lx + ly))]
  };
  std::vector<std::int32_t> brick_levels_;  // brick b's level vectors: levels_[brick_levels_[b] .. [b + 1])
  std::vector<LevelSlots> levels_;
  std::vector<std::int32_t> slots_;
};

class TraceCostSource final : public CostSource {
 public:
  // Keeps references: the table's storage and the index must outlive the source. `name` is what name() reports.
  TraceCostSource(CostTable table, const BoxIndex& index, std::string name)
      : table_(table), index_(&index), name_(std::move(name)) {}
  // Throws std::invalid_argument for a frame the trace does not have.
  void begin_frame(FrameIndex frame, const Camera& camera) override;
  // Throws std::invalid_argument naming the box when the trace does not have it.
  double job_cost_ms(const JobBox& job) override;
  [[nodiscard]] std::string_view name() const override { return name_; }

 private:
  CostTable table_;
  const BoxIndex* index_;
  std::string name_;
  const float* frame_costs_{nullptr};
};

}  // namespace brickyard
