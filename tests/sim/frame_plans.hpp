#pragma once
// Frame plans written by hand for the frame engine's tests: jobs per device in ms, a 1 Gb/s network (0.125 bytes/ns,
// so 1,000,000 bytes take 8 ms; a sub-image of 62,500 pixels at 16 bytes per pixel is those 1,000,000 bytes).
#include <cstdint>
#include <vector>

#include "sim/frame_engine.hpp"

namespace brickyard::test_plans {

inline constexpr std::int64_t kMs = 1'000'000;  // ns
inline constexpr std::int64_t kMegabytePixels = 62'500;

struct J {
  double ms;
  std::int64_t pixels{0};
  std::int32_t upload{-1};
};

inline FramePlan plan_of(const std::vector<std::vector<J>>& per_device, std::vector<FrameUpload> uploads = {},
                         SimTime start = SimTime::zero()) {
  FramePlan p;
  p.start = start;
  p.device_offset.push_back(0);
  for (const auto& jobs : per_device) {
    for (const J& j : jobs) p.jobs.push_back(FrameJob{SimTime::from_ms(j.ms), j.pixels, j.upload});
    p.device_offset.push_back(static_cast<std::int32_t>(p.jobs.size()));
  }
  p.uploads = std::move(uploads);
  return p;
}

inline EngineParams gigabit(int devices, SimTime latency = SimTime::zero()) {
  EngineParams e;
  e.devices = devices;
  e.bytes_per_ns = 0.125;
  e.latency = latency;
  return e;
}

}  // namespace brickyard::test_plans
