#include "sim/trace_cost_source.hpp"

#include <stdexcept>

namespace brickyard {

std::string describe(const JobBox& box) {
  std::string s = "brick " + std::to_string(box.brick.value());
  const auto triple = [&s](const char* label, const auto& v) {
    s += label;
    for (int a = 0; a < 3; ++a) {
      s += a == 0 ? '(' : ',';
      s += std::to_string(v[static_cast<std::size_t>(a)]);
    }
    s += ')';
  };
  triple(", levels ", box.level);
  triple(", indices ", box.index);
  return s;
}

BoxIndex::BoxIndex(const Trace& trace) {
  const std::vector<std::int32_t>& offset = trace.brick_offset;
  if (offset.empty() || offset.front() != 0 || static_cast<std::size_t>(offset.back()) != trace.boxes.size()) {
    throw std::invalid_argument("trace: brick_offset does not cover the trace's boxes");
  }
  brick_levels_.push_back(0);
  for (std::size_t b = 0; b + 1 < offset.size(); ++b) {
    const auto first = static_cast<std::size_t>(levels_.size());
    for (auto i = static_cast<std::size_t>(offset[b]); i < static_cast<std::size_t>(offset[b + 1]); ++i) {
      const JobBox& box = trace.boxes[i];
      if (box.brick.index() != b) {
        throw std::invalid_argument("trace: " + describe(box) + " is listed among the boxes of brick " +
                                    std::to_string(b));
      }
      if (box.depth() > 30) throw std::invalid_argument("trace: " + describe(box) + " is deeper than 30 levels");
      std::size_t l = first;
      while (l < levels_.size() && levels_[l].level != level_key(box)) ++l;
      if (l == levels_.size()) {
        levels_.push_back(LevelSlots{level_key(box), static_cast<std::int64_t>(slots_.size())});
        slots_.resize(slots_.size() + (std::size_t{1} << box.depth()), -1);
      }
      const std::int64_t slot = levels_[l].base + box.index[0] + (std::int64_t{box.index[1]} << box.level[0]) +
                                (std::int64_t{box.index[2]} << (box.level[0] + box.level[1]));
      std::int32_t& s = slots_[static_cast<std::size_t>(slot)];
      if (s >= 0) throw std::invalid_argument("trace: " + describe(box) + " is listed twice");
      s = static_cast<std::int32_t>(i);
    }
    brick_levels_.push_back(static_cast<std::int32_t>(levels_.size()));
  }
}

std::int32_t BoxIndex::find(const JobBox& box) const {
  const std::size_t b = box.brick.index();
  if (box.brick.value() < 0 || b + 1 >= brick_levels_.size()) return -1;
  const std::uint32_t key = level_key(box);
  for (auto l = static_cast<std::size_t>(brick_levels_[b]); l < static_cast<std::size_t>(brick_levels_[b + 1]); ++l) {
    const LevelSlots& ls = levels_[l];
    if (ls.level != key) continue;
    for (int a = 0; a < 3; ++a) {
      if ((box.index[a] >> box.level[a]) != 0) return -1;
    }
    const std::int64_t slot = ls.base + box.index[0] + (std::int64_t{box.index[1]} << box.level[0]) +
                              (std::int64_t{box.index[2]} << (box.level[0] + box.level[1]));
    return slots_[static_cast<std::size_t>(slot)];
  }
  return -1;
}

void TraceCostSource::begin_frame(FrameIndex frame, const Camera&) {
  if (frame.value() < 0 || frame.value() >= table_.frames) {
    throw std::invalid_argument(name_ + ": frame " + std::to_string(frame.value()) + " is beyond the trace's " +
                                std::to_string(table_.frames) + " frames");
  }
  frame_costs_ = table_.costs + frame.index() * table_.boxes;
}

double TraceCostSource::job_cost_ms(const JobBox& job) {
  const std::int32_t i = index_->find(job);
  if (i < 0) {
    throw std::invalid_argument(name_ + ": no cost for job box " + describe(job) +
                                " (deeper than the trace's depth or not reachable by the split rule)");
  }
  return static_cast<double>(frame_costs_[static_cast<std::size_t>(i)]);
}

}  // namespace brickyard
