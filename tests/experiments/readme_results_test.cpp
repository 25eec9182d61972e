// The README's heterogeneity, network and scaling results, asserted qualitatively on the shipped experiment files
// (experiments/hetero.json, network.json, scaling.json) with their first 200 frames: every point runs as the file
// says, only shorter. The bounds are loose on purpose (the README's 5000-frame numbers are given beside each), so
// that they hold for any reasonable camera regime and fail only when the finding itself goes away.
#include <gtest/gtest.h>

#include <algorithm>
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

FileRun run_file(const char* file, int frames, const std::vector<std::string>& sets = {}) {
  Experiment e = load_experiment(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/" + file);
  apply_set(e, parse_set_option("camera.frames=" + std::to_string(frames)));
  for (const std::string& s : sets) apply_set(e, parse_set_option(s));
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

// (variant, devices) → mean max render of each camera seed, in the order of the points' seeds.
std::map<std::pair<PolicyVariant, int>, std::vector<double>> per_seed_ms(const FileRun& r) {
  std::map<std::pair<PolicyVariant, int>, std::vector<double>> ms;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    auto& v = ms[{r.points[i].config.policy.variant, r.points[i].config.cluster.devices}];
    for (const RunResult* seed : seed_runs(r.results[i])) v.push_back(seed->metrics.mean_max_render_ms);
  }
  return ms;
}

// The closed form of `paths_file` on the trace's one path (seed 1) against the trace of `trace_file`, 1000 frames:
// Standard within `std_tolerance` of the trace's at 8 and 4 devices, every ratio to Standard within
// `ratio_tolerance` of the trace's.
void expect_closed_form_gives_the_traces_table1(const char* paths_file, const char* trace_file, double std_tolerance,
                                                double ratio_tolerance) {
  const auto fit = per_seed_ms(run_file(paths_file, 1000, {"camera.seeds=1"}));
  const auto trace = per_seed_ms(run_file(trace_file, 1000));
  ASSERT_EQ(fit.size(), 12u);
  ASSERT_EQ(trace.size(), 12u);
  for (const int d : {8, 4}) {
    const double fit_std = fit.at({PolicyVariant::standard, d})[0],
                 trace_std = trace.at({PolicyVariant::standard, d})[0];
    EXPECT_NEAR(fit_std / trace_std, 1.0, std_tolerance) << d;
    for (const auto& [key, ms] : fit) {
      if (key.second != d) continue;
      EXPECT_NEAR(ms[0] / fit_std, trace.at(key)[0] / trace_std, ratio_tolerance)
          << static_cast<int>(key.first) << " " << d;
    }
  }
}

TEST(ReadmeResults, TheClosedFormFittedToTheH100TraceGivesTheTracesTable1OnTheTracesPath) {
  // experiments/README.md (5000 frames of the trace's path): the closed form is 1.9% below the trace on Standard and
  // within 0.04 of its ratios to Standard; 1000 frames here (measured: 0.5% and 0.019).
  expect_closed_form_gives_the_traces_table1("table1-h100-paths.json", "table1-trace.json", 0.04, 0.04);
}

// Per camera path of `file` (its first `seeds` paths of `frames` frames): No Redundancy and No Job Split at 8 devices
// as ratios to Standard at 8, and Standard's speed-up from 4 to 8 devices.
struct PathRatios {
  std::vector<double> no_redundancy_8, no_split_8, speedup_4_to_8;
};

PathRatios path_ratios(const char* file, int frames, int seeds) {
  const auto ms = per_seed_ms(run_file(file, frames, {"camera.seeds=" + std::to_string(seeds)}));
  const auto& std8 = ms.at({PolicyVariant::standard, 8});
  EXPECT_EQ(std8.size(), static_cast<std::size_t>(seeds));
  PathRatios r;
  for (std::size_t s = 0; s < std8.size(); ++s) {
    r.no_redundancy_8.push_back(ms.at({PolicyVariant::no_redundancy, 8})[s] / std8[s]);
    r.no_split_8.push_back(ms.at({PolicyVariant::no_split, 8})[s] / std8[s]);
    r.speedup_4_to_8.push_back(ms.at({PolicyVariant::standard, 4})[s] / std8[s]);
  }
  return r;
}

// On every path: No Redundancy and No Job Split at 8 devices below the given ratios to Standard, the 4 → 8 speed-up
// below the given one.
void expect_on_every_path(const PathRatios& r, double no_redundancy_below, double no_split_below,
                          double speedup_below) {
  for (std::size_t s = 0; s < r.no_split_8.size(); ++s) {
    EXPECT_LT(r.no_redundancy_8[s], no_redundancy_below) << s;
    EXPECT_LT(r.no_split_8[s], no_split_below) << s;
    EXPECT_LT(r.speedup_4_to_8[s], speedup_below) << s;
  }
}

TEST(ReadmeResults, OnTheH100sCostsNoRedundancyAndNoJobSplitStayCloseToStandardOnEveryCameraPath) {
  // experiments/README.md (10 paths × 5000 frames): No Redundancy 1.019–1.063 × Standard at 8 devices, No Job Split
  // 0.988–1.000, 4 → 8 devices 1.85–1.92×: the paper's three failing findings fail on every path. 4 paths × 2000
  // frames.
  const PathRatios r = path_ratios("table1-h100-paths.json", 2000, 4);
  expect_on_every_path(r, 1.15, 1.15, 2.0);
  for (const double x : r.speedup_4_to_8) EXPECT_GT(x, 1.6);
}

TEST(ReadmeResults, TheClosedFormFittedToThePapersRegimeTraceGivesItsTable1OnItsPath) {
  // experiments/README.md, "Table 1 in the paper's regime" (5000 frames of the trace's path): the closed form is 1.7%
  // and 3.8% above the trace on Standard at 8 and 4 devices and within 0.032 of its ratios to Standard; 1000 frames
  // here.
  expect_closed_form_gives_the_traces_table1("table1-2704-paths.json", "table1-trace-2704.json", 0.06, 0.05);
}

TEST(ReadmeResults, InThePapersRegimeSplittingCostsTimeOnMostCameraPaths) {
  // experiments/README.md (10 paths × 5000 frames): No Job Split 0.914–0.978 × Standard at 8 devices, 4 → 8 devices
  // 1.79–1.89×; over the first 2000 frames of the paths 8 of 10 still have No Job Split below 0.99 × Standard and all
  // stay below 2×, while No Redundancy reaches 1.23 on one (seed 2). 4 paths × 2000 frames (measured: No Job Split
  // 0.924, 1.032, 0.971, 0.921; 4 → 8 at most 1.914).
  const PathRatios r = path_ratios("table1-2704-paths.json", 2000, 4);
  for (const double x : r.speedup_4_to_8) EXPECT_LT(x, 2.0);
  EXPECT_GE(std::count_if(r.no_split_8.begin(), r.no_split_8.end(), [](double x) { return x < 0.99; }), 3);
}

TEST(ReadmeResults, TheClosedFormFittedToThe256TraceInThePapersRegimeGivesItsTable1OnItsPath) {
  // experiments/README.md, "With 256³ bricks on other paths" (5000 frames of the trace's path): the closed form is
  // 0.9% and 1.0% above the trace on Standard at 8 and 4 devices, every ratio within 0.019; 1000 frames here
  // (measured: 1.7% and 2.2% below, ratios within 0.019).
  expect_closed_form_gives_the_traces_table1("table1-256-2704-paths.json", "table1-trace-256-2704.json", 0.04, 0.04);
}

TEST(ReadmeResults, With256BricksInThePapersRegimeSplittingCostsTimeOnEveryCameraPath) {
  // experiments/README.md (10 paths × 5000 frames): No Job Split 0.940–0.979 × Standard at 8 devices, No Redundancy
  // 0.982–1.048, 4 → 8 devices 1.85–1.93×. 4 paths × 2000 frames (measured: No Job Split 0.938–0.979, No Redundancy
  // 0.983–1.066, 4 → 8 at most 1.922).
  expect_on_every_path(path_ratios("table1-256-2704-paths.json", 2000, 4), 1.15, 0.99, 2.0);
}

TEST(ReadmeResults, TheFidelityComparisonKeepsEachPointsPerJobErrorsAgainstTheReference) {
  // experiments/README.md, "The fidelity comparison": a point's job_error_median and job_error_p95 are its jobs'
  // errors against costs.reference, carried from its run into its result; the trace rung against itself has none.
  const FileRun r = run_file("fidelity-2704.json", 20);
  ASSERT_EQ(r.results.size(), 48u);
  for (std::size_t i = 0; i < r.results.size(); ++i) {
    const RunMetrics& m = r.results[i].result.metrics;
    ASSERT_EQ(r.results[i].per_seed.size(), 1u);
    const RunMetrics& run = r.results[i].per_seed[0].metrics;
    EXPECT_GT(m.job_errors, 0) << i;
    EXPECT_EQ(m.job_errors, run.job_errors) << i;
    EXPECT_EQ(m.job_error_median, run.job_error_median) << i;
    EXPECT_EQ(m.job_error_p95, run.job_error_p95) << i;
    if (r.points[i].config.costs.source == CostSourceKind::trace) {
      EXPECT_EQ(m.job_error_p95, 0.0) << i;
    } else {
      EXPECT_GT(m.job_error_median, 0.01) << i;  // measured: 3.5–5.5% over 600 frames
      EXPECT_LT(m.job_error_median, 0.2) << i;
    }
  }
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
