// Numerical hard cases of sim/: very many simultaneous events, and frames of extreme or perfectly equal costs.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/trace.hpp"
#include "sim/event_queue.hpp"
#include "sim/simulator.hpp"
#include "tests/sim/equal_cost_scene.hpp"

namespace brickyard {
namespace {

TEST(HardCases, TenMillionEventsAtOneTimestampPopInInsertionOrderInEveryLane) {
  // A heap is not stable: only the insertion sequence keeps simultaneous events in order. 10^7 events at one
  // time go through the heap in 100 batches of 10^5 (the batches bound the memory; the sequence never restarts),
  // their payload counting up; then 10^6 through the three lanes interleaved.
  EventQueue q;
  q.reset(3);
  const SimTime t = SimTime::from_ns(123456789);
  std::int32_t pushed = 0, expected = 0;
  for (int batch = 0; batch < 100; ++batch) {
    for (int i = 0; i < 100000; ++i) q.push(t, EventKind::job_done, pushed++);
    while (!q.empty()) {
      const Event e = q.pop();
      if (e.a != expected || e.time != t) FAIL() << "event " << e.a << " popped where " << expected << " was due";
      ++expected;
    }
  }
  EXPECT_EQ(expected, 10'000'000);
  EXPECT_EQ(q.now(), t);

  q.reset(3);
  pushed = 0;
  expected = 0;
  for (int batch = 0; batch < 10; ++batch) {
    for (int i = 0; i < 100000; ++i) {
      switch (pushed % 4) {
        case 0:
          q.push(t, EventKind::arrival, pushed);
          break;
        case 1:
          q.push_in_order(t, EventKind::link_done, pushed);
          break;
        default:
          q.set_timer(pushed % 2, t, EventKind::job_done, pushed);
          break;  // replaces nothing: popped below
      }
      ++pushed;
      if (pushed % 4 == 0) {
        // Pop the four just pushed: the timers' slots are free again for the next four.
        for (int k = 0; k < 4; ++k) {
          const Event e = q.pop();
          if (e.a != expected) FAIL() << "event " << e.a << " popped where " << expected << " was due";
          ++expected;
        }
      }
    }
  }
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(expected, 1'000'000);
}

TEST(HardCases, AllEqualCostsGiveEveryDeviceItsShareByIdEveryFrame) {
  // 10 bricks of 2 ms on 4 devices, all holding all: greedy deals the tied jobs out by job then device id, job j
  // to device j mod 4 (by hand), so the loads are 6, 6, 4, 4 ms in every frame, and identical on a second run.
  const SimConfig c = equal_cost_scene(10, 4, 5, 2.0f, "equal");
  const RunResult r = simulate(c);
  ASSERT_EQ(r.frames.size(), 5u);
  for (const FrameRecord& f : r.frames) EXPECT_EQ(f.device_render_ms, (std::vector<double>{6, 6, 4, 4}));
  const RunResult again = simulate(c);
  for (std::size_t f = 0; f < r.frames.size(); ++f)
    EXPECT_EQ(again.frames[f].device_render_ms, r.frames[f].device_render_ms);
}

TEST(HardCases, JobCostsOfANanosecondAndOfElevenDaysSimulateWithoutLosingEither) {
  // One frame where each of 8 bricks costs 10^9 ms (11.6 days) on 2 devices: 4 bricks each, 4·10^9 ms of render
  // time per device, exact in integer nanoseconds (by hand). And one where each costs 10^-9 ms: below a nanosecond,
  // so render times round to 0 ns — the simulator reports 0, never a negative or NaN time.
  SimConfig big = equal_cost_scene(8, 2, 2, 1e9f, "huge");
  big.policy.r_ms = 1e12;  // no splitting
  const RunResult rb = simulate(big);
  for (const FrameRecord& f : rb.frames) EXPECT_EQ(f.device_render_ms, (std::vector<double>{4e9, 4e9}));
  EXPECT_EQ(rb.metrics.mean_max_render_ms, 4e9);
  SimConfig tiny = equal_cost_scene(8, 2, 2, 1e-9f, "tiny");
  const RunResult rt = simulate(tiny);
  for (const FrameRecord& f : rt.frames) {
    EXPECT_EQ(f.device_render_ms, (std::vector<double>{0, 0}));
    EXPECT_EQ(f.frame_ms, 0.0);
  }
}

}  // namespace
}  // namespace brickyard
