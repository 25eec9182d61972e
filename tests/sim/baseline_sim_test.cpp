#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/baseline.hpp"
#include "sim/simulator.hpp"
#include "small_scene.hpp"

namespace brickyard {
namespace {

SimConfig with_baseline(BaselineKind k) {
  SimConfig c = small_config();
  c.policy.baseline = k;
  return c;
}

// In whole nanoseconds, as the simulator keeps time, so that the order of the devices does not round the sum.
double total(const std::vector<double>& v) {
  std::int64_t ns = 0;
  for (const double ms : v) ns += std::llround(ms * 1e6);
  return static_cast<double>(ns) * 1e-6;
}

// The frame's whole-brick costs summed, from an independent run: No Job Split renders every brick once, whole.
std::vector<double> whole_brick_totals() {
  SimConfig c = small_config();
  c.policy.variant = PolicyVariant::no_split;
  std::vector<double> totals;
  for (const FrameRecord& f : simulate(c, {}).frames) totals.push_back(total(f.device_render_ms));
  return totals;
}

TEST(Baselines, RoundRobinHoldsBrickBOnDeviceBModDAndRendersEachBrickOnce) {
  const RunResult r = simulate(with_baseline(BaselineKind::round_robin), {});
  ASSERT_EQ(r.distribution.bricks_of.size(), 4U);
  EXPECT_EQ(r.distribution.bricks_of[1].front(), BrickId(1));
  EXPECT_EQ(r.distribution.bricks_of[1][1], BrickId(5));
  EXPECT_EQ(r.distribution.bricks_of[0].size(), 7U);  // 27 = 7 + 7 + 7 + 6
  EXPECT_EQ(r.distribution.bricks_of[3].size(), 6U);
  EXPECT_DOUBLE_EQ(r.metrics.redundancy, 1.0);
  EXPECT_DOUBLE_EQ(r.metrics.jobs_per_frame, 27.0);
  const std::vector<double> totals = whole_brick_totals();
  ASSERT_EQ(r.frames.size(), totals.size());
  for (std::size_t f = 0; f < totals.size(); ++f) EXPECT_EQ(total(r.frames[f].device_render_ms), totals[f]);
}

TEST(Baselines, EveryStaticAssignmentRendersTheSameWorkOnOneCopyPerBrick) {
  const std::vector<double> totals = whole_brick_totals();
  for (const auto k : {BaselineKind::contiguous, BaselineKind::random}) {
    const RunResult r = simulate(with_baseline(k), {});
    EXPECT_DOUBLE_EQ(r.metrics.redundancy, 1.0) << to_string(k);
    for (std::size_t f = 0; f < totals.size(); ++f) {
      EXPECT_EQ(total(r.frames[f].device_render_ms), totals[f]) << to_string(k) << " frame " << f;
    }
  }
}

TEST(Baselines, ReplicatedSharesEveryBrickEvenlyAmongItsHolders) {
  const RunResult r = simulate(with_baseline(BaselineKind::replicated), {});
  // The paper's redundant distribution, one share per copy.
  SimConfig standard = small_config();
  EXPECT_EQ(r.distribution.bricks_of, simulate(standard, {}).distribution.bricks_of);
  EXPECT_DOUBLE_EQ(r.metrics.jobs_per_frame, r.metrics.redundancy * 27);
  const std::vector<double> totals = whole_brick_totals();
  for (std::size_t f = 0; f < totals.size(); ++f) {
    EXPECT_NEAR(total(r.frames[f].device_render_ms), totals[f], 1e-4) << "frame " << f;  // shares round to ns
  }
}

TEST(Baselines, LptMovesBricksAndEveryMoveSendsTheBrickOverTheNetwork) {
  const RunResult r = simulate(with_baseline(BaselineKind::lpt), {});
  ASSERT_EQ(r.frames.size(), 12U);
  EXPECT_EQ(r.frames[0].bricks_moved, 0);  // equal first estimates: LPT keeps the round robin it starts from
  const std::int64_t brick_bytes = 34 * 34 * 34 * 2;
  std::int64_t moved = 0;
  for (const FrameRecord& f : r.frames) {
    EXPECT_EQ(f.bytes_moved, f.bricks_moved * brick_bytes) << "frame " << f.frame;  // render only: no other traffic
    if (f.bricks_moved > 0) {
      EXPECT_GT(f.frame_ms, f.max_render_ms) << "frame " << f.frame;  // it waits for them
    }
    moved += f.bricks_moved;
  }
  EXPECT_GT(moved, 0);
  EXPECT_DOUBLE_EQ(r.metrics.bricks_moved_per_frame, static_cast<double>(moved) / 12);
  EXPECT_DOUBLE_EQ(r.metrics.bytes_moved_per_frame, static_cast<double>(moved * brick_bytes) / 12);
}

TEST(Baselines, TheEqualizerRendersAllTheWorkFromItsWindows) {
  const RunResult r = simulate(with_baseline(BaselineKind::equalizer), {});
  for (const auto& held : r.distribution.bricks_of) EXPECT_EQ(held.size(), 13U);  // 1 MiB holds 13 bricks
  const std::vector<double> totals = whole_brick_totals();
  for (std::size_t f = 0; f < totals.size(); ++f) {
    EXPECT_NEAR(total(r.frames[f].device_render_ms), totals[f], 1e-4) << "frame " << f;
  }
}

TEST(Baselines, TheSchedulerTimeModelCountsWhatEachBaselineDecides) {
  for (const auto& [k, decisions] : std::vector<std::pair<BaselineKind, double>>{
           {BaselineKind::round_robin, 0}, {BaselineKind::lpt, 27}, {BaselineKind::equalizer, 4}}) {
    SimConfig c = with_baseline(k);
    c.effects.scheduler_time = SchedulerTimeEffect{false, 1000};
    EXPECT_DOUBLE_EQ(simulate(c, {}).metrics.mean_scheduler_ms, decisions * 1e-3) << to_string(k);
  }
}

TEST(Baselines, EstimateNoiseIsRefusedWithABaseline) {
  SimConfig c = with_baseline(BaselineKind::lpt);
  c.effects.estimate_noise = EstimateNoiseEffect{};
  try {
    (void)simulate(c, {});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("effects:", 0), 0U) << e.what();
  }
}

TEST(TraceFrame, TheTracedFramesJobsAddUpToItsDeviceRenderTimes) {
  SimConfig c = small_config();
  c.effects.image_transfer = ImageTransferEffect{};
  c.effects.compositing = CompositingEffect{};
  RunOptions options;
  options.trace_frame = 5;
  const RunResult r = simulate(c, options);
  std::vector<double> busy(4, 0.0);
  int composites = 0, images = 0;
  for (const EngineTraceEvent& e : r.trace) {
    EXPECT_LE(e.start, e.end);
    if (e.kind == EngineTraceEvent::Kind::job) busy[static_cast<std::size_t>(e.device)] += (e.end - e.start).ms();
    composites += e.kind == EngineTraceEvent::Kind::composite ? 1 : 0;
    images += e.kind == EngineTraceEvent::Kind::image ? 1 : 0;
  }
  for (std::size_t d = 0; d < 4; ++d) EXPECT_NEAR(busy[d], r.frames[5].device_render_ms[d], 1e-9) << d;
  EXPECT_EQ(composites, 1);
  EXPECT_GT(images, 0);
  EXPECT_TRUE(simulate(c, {}).trace.empty());  // not asked for: nothing recorded
}

}  // namespace
}  // namespace brickyard
