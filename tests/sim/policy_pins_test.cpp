// Focused tests of simulator decisions that a plausible bug would change without any other test noticing: Eq. 2's b
// is the largest copy count (not the device count), and jobs that wait for a brick upload are rendered last.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/distribution.hpp"
#include "core/trace.hpp"
#include "sim/simulator.hpp"
#include "tests/support/trace_fixture.hpp"

namespace brickyard {
namespace {

// A trace of the scene up to depth `depth`: every box of brick b at depth k costs whole_ms[f][b] / 2^k in frame f.
std::string write_trace_of(const SimConfig& c, const std::vector<std::vector<float>>& whole_ms, int depth,
                           const std::string& name) {
  const Trace t =
      hand_built_trace(c, static_cast<std::int32_t>(whole_ms.size()), depth, [&](std::int32_t f, const JobBox& j) {
        return whole_ms[static_cast<std::size_t>(f)][j.brick.index()] / static_cast<float>(1 << j.depth());
      });
  return write_test_trace(t, "pins_" + name);
}

TEST(PolicyPins, EqTwosBIsTheLargestCopyCountNotTheDeviceCount) {
  // Four devices with room for one brick each hold the two bricks twice: b = 2 while there are 4 devices. With
  // r = 0, a = total / (4 · b²). Whole bricks cost 7 and 0.25 ms (halves 3.5 and 0.125).
  // Frame 0: estimates 1 and 1 (the initial estimate), a = 2/16: both bricks split (depth 1 is the trace's limit).
  // Frame 1: estimates 3.5, 3.5, 0.125, 0.125, total 7.25, a = 7.25/16 = 0.453: brick 1's halves sum to 0.25 ≤ a
  //   and merge: 3 jobs. Had b been the device count (4), a = 7.25/64 = 0.113 < 0.25: no merge, 4 jobs.
  // Frame 2: the same as frame 1 (by hand).
  SimConfig c = two_brick_trace_scene(4, 1);
  c.policy.r_ms = 0;
  c.costs.trace_path = write_trace_of(c, {{7, 0.25f}, {7, 0.25f}, {7, 0.25f}}, 1, "eq2_b");
  const RunResult r = simulate(c);
  ASSERT_EQ(max_copies(r.distribution, 2), 2);
  for (const auto& held : r.distribution.bricks_of) ASSERT_EQ(held.size(), 1u);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.frames[0].jobs, 4);
  EXPECT_EQ(r.frames[1].jobs, 3);
  EXPECT_EQ(r.frames[1].merges, 1);
  EXPECT_EQ(r.frames[2].jobs, 3);
}

TEST(PolicyPins, AJobWaitingForAnUploadIsRenderedLastSoTheUploadOverlapsTheDevicesOtherWork) {
  // One device with room for one of the two bricks; the other is uploaded every frame: C = 5 ms, 574,992 bytes at
  // 1 Gb/s (4.599936 ms), 50 µs latency: it is there 9.649936 ms after the frame starts. The held brick (1 or
  // 3 ms) is rendered meanwhile, so the frame ends at 9.649936 + the uploaded brick's cost, whichever brick has
  // the higher estimate (by hand). Rendering the upload's job first would idle the device until it arrives and
  // add the held brick's cost: +1 or +3 ms whenever the uploaded brick is the more expensive one.
  for (const bool expensive_first : {false, true}) {
    SimConfig c = two_brick_trace_scene(1, 1);
    c.effects.brick_upload = BrickUploadEffect{5.0};
    const std::vector<float> costs = expensive_first ? std::vector<float>{3, 1} : std::vector<float>{1, 3};
    c.costs.trace_path = write_trace_of(c, {costs, costs, costs}, 0, expensive_first ? "upload_a" : "upload_b");
    const RunResult r = simulate(c);
    ASSERT_EQ(r.distribution.bricks_of[0].size(), 1u);
    const std::size_t unheld = r.distribution.bricks_of[0][0] == BrickId(0) ? 1 : 0;
    for (const FrameRecord& f : r.frames) {
      EXPECT_DOUBLE_EQ(f.frame_ms, 9.649936 + costs[unheld]) << "frame " << f.frame;
      EXPECT_EQ(f.device_render_ms[0], 4.0);
      // The scheduler charges the upload C plus its transfer and latency (9.649936 ms): on one device its lower bound
      // is the estimates' sum plus that (frame 0: two initial estimates of 1 ms; then the costs, 4 ms).
      EXPECT_DOUBLE_EQ(f.lower_bound_ms, (f.frame == 0 ? 2.0 : 4.0) + 9.649936) << "frame " << f.frame;
    }
  }
}

}  // namespace
}  // namespace brickyard
