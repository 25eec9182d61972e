// The README's heterogeneity, network and scaling results, asserted qualitatively on the shipped experiment files
// (experiments/hetero.json, network.json, scaling.json) with their first 200 frames: every point runs as the file
// says, only shorter. The bounds are loose on purpose (the README's 5000-frame numbers are given beside each), so
// that they hold for any reasonable camera regime and fail only when the finding itself goes away.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "experiments/config.hpp"
#include "experiments/runner.hpp"
#include "tests/sim/equal_cost_scene.hpp"

namespace brickyard {
namespace {

struct FileRun {
  std::vector<Point> points;
  std::vector<PointResult> results;
};

FileRun run_file(const char* file, int frames) {
  Experiment e = load_experiment(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/" + file);
  apply_set(e, parse_set_option("camera.frames=" + std::to_string(frames)));
  FileRun r;
  r.points = expand_points(e);
  RunnerOptions options;
  options.threads = 2;
  r.results = run_points(r.points, options);
  for (const PointResult& p : r.results) EXPECT_TRUE(p.finished);
  return r;
}

TEST(ReadmeResults, HeterogeneousDevicesBarelyChangeStandardButSlowNoRedundancyDownSinceRedundancyRoutesWork) {
  // README (5000 frames): Standard 64.1 ms equal, 63.6 ms heterogeneous; No Redundancy 69.3 → 110.8 ms.
  const FileRun r = run_file("hetero.json", 200);
  std::map<std::pair<bool, PolicyVariant>, double> ms;  // (heterogeneous, variant) → mean max render
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const SimConfig& c = r.points[i].config;
    ms[{!c.cluster.speeds.empty(), c.policy.variant}] = r.results[i].result.metrics.mean_max_render_ms;
  }
  ASSERT_EQ(ms.size(), 4u);
  const double std_equal = ms.at({false, PolicyVariant::standard});
  const double std_hetero = ms.at({true, PolicyVariant::standard});
  const double nored_equal = ms.at({false, PolicyVariant::no_redundancy});
  const double nored_hetero = ms.at({true, PolicyVariant::no_redundancy});
  EXPECT_NEAR(std_hetero / std_equal, 1.0, 0.05);
  EXPECT_GT(nored_hetero / nored_equal, 1.3);
  EXPECT_GT(nored_hetero / std_hetero, 1.3);
}

TEST(ReadmeResults, GigabitMakesFrameTimeFarExceedRenderTimeWhileOneHundredGigabitIsCloseToIdeal) {
  // README (5000 frames, 8 devices): 64.1 ms rendering; 65.9 ms end to end ideal and at 100 Gb/s, 516 ms at 1 Gb/s.
  // The bounds below are far from those numbers on purpose.
  const FileRun r = run_file("network.json", 200);
  std::map<std::pair<double, int>, const RunMetrics*> m;  // (bandwidth, devices)
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const SimConfig& c = r.points[i].config;
    m[{c.cluster.network.bandwidth_gbps, c.cluster.devices}] = &r.results[i].result.metrics;
  }
  ASSERT_EQ(m.size(), 6u);
  for (const int devices : {4, 8}) {
    const RunMetrics& ideal = *m.at({1e6, devices});
    const RunMetrics& gigabit = *m.at({1.0, devices});
    const RunMetrics& fast = *m.at({100.0, devices});
    EXPECT_GE(ideal.mean_frame_ms, ideal.mean_max_render_ms) << devices;
    // 200 frames (brickyard run experiments/network.json --frames 200): 8 devices render 73.6 ms and take 525.9 ms
    // end to end at 1 Gb/s, 4 devices 144.1 and 277.0 ms (104 against 28 sub-images a frame into one compositor).
    EXPECT_GT(gigabit.mean_frame_ms, (devices == 8 ? 3.0 : 1.5) * gigabit.mean_max_render_ms) << devices;
    EXPECT_LT(fast.mean_frame_ms, 1.05 * ideal.mean_frame_ms) << devices;
    EXPECT_LT(ideal.mean_frame_ms, 1.1 * ideal.mean_max_render_ms) << devices;
  }
}

TEST(ReadmeResults, StandardScalesNearLinearlyFromThreeToEightDevicesAndTheSpreadNarrows) {
  // README (5000 frames): max render 165.1 ms at 3 devices, 64.1 ms at 8: 2.58× for 2.67× the devices; the gap
  // between slowest and fastest device narrows as redundancy rises.
  const FileRun r = run_file("scaling.json", 200);
  std::map<int, const RunMetrics*> m;
  for (std::size_t i = 0; i < r.points.size(); ++i)
    m[r.points[i].config.cluster.devices] = &r.results[i].result.metrics;
  ASSERT_EQ(m.size(), 6u);
  for (int d = 4; d <= 8; ++d) {
    EXPECT_LT(m.at(d)->mean_max_render_ms, m.at(d - 1)->mean_max_render_ms) << d;
    EXPECT_GT(m.at(d)->redundancy, m.at(d - 1)->redundancy) << d;
  }
  const double speedup = m.at(3)->mean_max_render_ms / m.at(8)->mean_max_render_ms;
  EXPECT_GT(speedup, 0.85 * 8.0 / 3.0);
  EXPECT_LT(speedup, 1.15 * 8.0 / 3.0);
  const auto spread = [&](int d) { return 1.0 - m.at(d)->mean_min_render_ms / m.at(d)->mean_max_render_ms; };
  EXPECT_LT(spread(8), spread(3));
}

TEST(HardCases, AllEqualCostsGiveTheSameResultsOnOneAndOnTwoThreads) {
  // Six points whose every job costs the same: all scheduling decisions are ties, broken by id. The runner's
  // results must not depend on which thread ran which point or in what order they finished.
  std::vector<Point> points;
  for (int d = 1; d <= 6; ++d) {
    Point p;
    p.config = equal_cost_scene(9, d, 4, 1.5f, "threads_" + std::to_string(d));
    points.push_back(std::move(p));
  }
  RunnerOptions one, two;
  one.threads = 1;
  two.threads = 2;
  one.keep_frames = two.keep_frames = true;
  const std::vector<PointResult> a = run_points(points, one), b = run_points(points, two);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].result.frames.size(), b[i].result.frames.size());
    for (std::size_t f = 0; f < a[i].result.frames.size(); ++f) {
      EXPECT_EQ(a[i].result.frames[f].device_render_ms, b[i].result.frames[f].device_render_ms) << i << " " << f;
    }
    EXPECT_EQ(a[i].result.distribution.bricks_of, b[i].result.distribution.bricks_of);
  }
}

}  // namespace
}  // namespace brickyard
