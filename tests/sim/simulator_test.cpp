#include "sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "small_scene.hpp"

namespace brickyard {
namespace {

SimConfig small_config() { return small_scene(); }

RunResult run(const SimConfig& c, CostCache* cache = nullptr) { return simulate(c, {}, cache); }

// Everything a run reports except its wall time.
void expect_same_results(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.metrics.mean_max_render_ms, b.metrics.mean_max_render_ms);
  EXPECT_EQ(a.metrics.mean_min_render_ms, b.metrics.mean_min_render_ms);
  EXPECT_EQ(a.metrics.mean_frame_ms, b.metrics.mean_frame_ms);
  EXPECT_EQ(a.metrics.redundancy, b.metrics.redundancy);
  EXPECT_EQ(a.metrics.jobs_per_frame, b.metrics.jobs_per_frame);
  EXPECT_EQ(a.metrics.frames, b.metrics.frames);
  EXPECT_EQ(a.metrics.events, b.metrics.events);
  EXPECT_EQ(a.distribution.bricks_of, b.distribution.bricks_of);
  EXPECT_EQ(a.listing2.rounds, b.listing2.rounds);
  EXPECT_EQ(a.listing2.swaps, b.listing2.swaps);
  EXPECT_EQ(a.listing2.converged, b.listing2.converged);
  EXPECT_EQ(a.listing2.table_too_large, b.listing2.table_too_large);
  EXPECT_EQ(a.effects, b.effects);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    const FrameRecord& x = a.frames[f];
    const FrameRecord& y = b.frames[f];
    EXPECT_EQ(x.frame, y.frame);
    EXPECT_EQ(x.device_render_ms, y.device_render_ms) << "frame " << f;
    EXPECT_EQ(x.max_render_ms, y.max_render_ms);
    EXPECT_EQ(x.min_render_ms, y.min_render_ms);
    EXPECT_EQ(x.frame_ms, y.frame_ms) << "frame " << f;
    EXPECT_EQ(x.jobs, y.jobs);
    EXPECT_EQ(x.splits, y.splits);
    EXPECT_EQ(x.merges, y.merges);
    EXPECT_EQ(x.bytes_moved, y.bytes_moved);
    EXPECT_EQ(x.events, y.events);
    EXPECT_EQ(x.lower_bound_ms, y.lower_bound_ms);
  }
}

// What rendering alone decides: the jobs and every device's render time, frame by frame.
void expect_same_render(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.metrics.mean_max_render_ms, b.metrics.mean_max_render_ms);
  EXPECT_EQ(a.metrics.mean_min_render_ms, b.metrics.mean_min_render_ms);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    EXPECT_EQ(a.frames[f].device_render_ms, b.frames[f].device_render_ms) << "frame " << f;
    EXPECT_EQ(a.frames[f].jobs, b.frames[f].jobs);
    EXPECT_EQ(a.frames[f].splits, b.frames[f].splits);
  }
}

SimConfig all_effects(SimConfig c) {
  c.effects.image_transfer = ImageTransferEffect{};
  c.effects.compositing = CompositingEffect{};
  c.effects.timing_broadcast = TimingBroadcastEffect{};
  c.effects.scheduler_time = SchedulerTimeEffect{};
  c.effects.estimate_noise = EstimateNoiseEffect{};
  c.effects.device_speeds = true;
  c.cluster.speeds = {1.0, 1.5, 0.75, 2.0};
  return c;
}

TEST(Simulate, RendersEveryFrameAndSplitsTheExpensiveBricks) {
  const RunResult r = run(small_config());
  ASSERT_EQ(r.frames.size(), 12u);
  EXPECT_EQ(r.metrics.frames, 12);
  EXPECT_GT(r.metrics.mean_max_render_ms, 0.0);
  EXPECT_GT(r.metrics.jobs_per_frame, 27.0);  // some frame split a brick
  EXPECT_EQ(r.effects, std::vector<std::string>{"render"});
  EXPECT_TRUE(r.reproducible);
}

TEST(Simulate, TheTableOneMetricIsTheMeanOverFramesOfTheSlowestDevicesRenderSum) {
  const RunResult r = run(small_config());
  double sum_max = 0, sum_min = 0;
  for (const FrameRecord& f : r.frames) {
    double hi = 0, lo = 1e300;
    for (const double d : f.device_render_ms) {
      hi = std::max(hi, d);
      lo = std::min(lo, d);
    }
    EXPECT_EQ(f.max_render_ms, hi);
    EXPECT_EQ(f.min_render_ms, lo);
    sum_max += hi;
    sum_min += lo;
  }
  EXPECT_NEAR(r.metrics.mean_max_render_ms, sum_max / 12, 1e-9);
  EXPECT_NEAR(r.metrics.mean_min_render_ms, sum_min / 12, 1e-9);
}

TEST(Simulate, RenderOnlyFrameTimeIsTheMaxRenderTimeAndEveryEventIsAJob) {
  const RunResult r = run(small_config());
  for (const FrameRecord& f : r.frames) {
    EXPECT_EQ(f.frame_ms, f.max_render_ms);
    EXPECT_EQ(f.events, f.jobs);
    EXPECT_EQ(f.bytes_moved, 0);
  }
  EXPECT_EQ(r.metrics.mean_frame_ms, r.metrics.mean_max_render_ms);
}

TEST(Simulate, TheSameConfigurationGivesBitIdenticalResults) {
  const SimConfig c = all_effects(small_config());
  expect_same_results(run(c), run(c));
}

TEST(Simulate, TwoSimulationsInTwoThreadsGiveWhatTheyGiveAlone) {
  SimConfig a = all_effects(small_config());
  SimConfig b = small_config();
  b.policy.variant = PolicyVariant::cluster_no_redundancy;
  b.cluster.devices = 3;
  b.seed = 7;
  const RunResult alone_a = run(a), alone_b = run(b);
  for (const bool shared : {false, true}) {
    CostCache cache;
    RunResult ta, tb;
    std::thread t1([&] { ta = run(a, shared ? &cache : nullptr); });
    std::thread t2([&] { tb = run(b, shared ? &cache : nullptr); });
    t1.join();
    t2.join();
    expect_same_results(ta, alone_a);
    expect_same_results(tb, alone_b);
  }
}

TEST(Simulate, ASharedCostCacheGivesTheResultsOfNoCache) {
  SimConfig a = small_config();
  SimConfig b = small_config();
  b.camera.seed = 3;  // other costs: must not be served from a's entry
  SimConfig c = small_config();
  c.policy.variant = PolicyVariant::no_split;  // same costs as a: served from a's entry
  c.cluster.devices = 5;
  CostCache cache;
  expect_same_results(run(b, &cache), run(b));
  expect_same_results(run(a, &cache), run(a));
  expect_same_results(run(c, &cache), run(c));
  expect_same_results(run(a, &cache), run(a));
}

TEST(Simulate, ProgressIsReportedEveryFrameAndFalseStopsEarly) {
  std::vector<std::int64_t> seen;
  RunOptions o;
  o.progress = [&](std::int64_t done, std::int64_t total) {
    EXPECT_EQ(total, 12);
    seen.push_back(done);
    return done < 5;
  };
  const RunResult r = simulate(small_config(), o);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(r.metrics.frames, 5);
  EXPECT_EQ(r.frames.size(), 5u);
  // The frames done are the first five frames of the full run.
  const RunResult full = run(small_config());
  for (std::size_t f = 0; f < 5; ++f) EXPECT_EQ(r.frames[f].device_render_ms, full.frames[f].device_render_ms);
}

TEST(Simulate, WithoutKeepFramesOnlyTheMetricsAreReturned) {
  RunOptions o;
  o.keep_frames = false;
  const RunResult r = simulate(small_config(), o);
  EXPECT_TRUE(r.frames.empty());
  EXPECT_EQ(r.metrics.mean_max_render_ms, run(small_config()).metrics.mean_max_render_ms);
}

TEST(Simulate, ReportsTheRedundancyOfItsDistribution) {
  const RunResult r = run(small_config());
  std::size_t held = 0;
  for (const auto& d : r.distribution.bricks_of) held += d.size();
  EXPECT_EQ(r.metrics.redundancy, static_cast<double>(held) / 27.0);
  EXPECT_EQ(held, 4u * 13u);  // 1 MiB holds 13 bricks of 34³ × 2 bytes
}

// --- effects -----------------------------------------------------------------------------------------------------

struct NeutralEffect {
  const char* name;
  void (*add)(SimConfig&);
  bool adds_events;  // whether its neutral form still adds events of its own (zero-length ones)
};

class EffectIsolation : public testing::TestWithParam<NeutralEffect> {};

// A listed effect whose parameters make it do nothing leaves rendering as it was; where its neutral form adds no
// events, it leaves everything as it was. An effect that is not listed therefore adds nothing either: the render-only
// scene's events are exactly its jobs (RenderOnlyFrameTimeIsTheMaxRenderTimeAndEveryEventIsAJob).
TEST_P(EffectIsolation, AListedEffectWithZeroParametersGivesTheSameRenderMetrics) {
  const SimConfig base = small_config();
  SimConfig with = base;
  GetParam().add(with);
  const RunResult a = run(base), b = run(with);
  expect_same_render(a, b);
  EXPECT_EQ(b.effects.size(), 2u);
  EXPECT_EQ(b.effects[1], GetParam().name);
  if (!GetParam().adds_events) {
    for (std::size_t f = 0; f < a.frames.size(); ++f) {
      EXPECT_EQ(a.frames[f].events, b.frames[f].events);
      EXPECT_EQ(a.frames[f].frame_ms, b.frames[f].frame_ms);
    }
  } else {
    for (std::size_t f = 0; f < a.frames.size(); ++f) {
      EXPECT_GT(b.frames[f].events, a.frames[f].events);
      EXPECT_EQ(a.frames[f].frame_ms, b.frames[f].frame_ms);  // zero-length events end no later
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Effects, EffectIsolation,
    testing::Values(
        NeutralEffect{"image_transfer",
                      [](SimConfig& c) {
                        c.effects.image_transfer = ImageTransferEffect{0, 0};
                        c.cluster.network.latency_us = 0;
                      },
                      true},
        NeutralEffect{"compositing", [](SimConfig& c) { c.effects.compositing = CompositingEffect{0.0}; }, true},
        NeutralEffect{"timing_broadcast",
                      [](SimConfig& c) {
                        c.effects.timing_broadcast = TimingBroadcastEffect{0};
                        c.cluster.network.latency_us = 0;
                      },
                      true},
        NeutralEffect{"scheduler_time",
                      [](SimConfig& c) {
                        c.effects.scheduler_time = SchedulerTimeEffect{false, 0};
                      },
                      false},
        NeutralEffect{"brick_upload", [](SimConfig& c) { c.effects.brick_upload = BrickUploadEffect{}; }, false},
        NeutralEffect{"estimate_noise", [](SimConfig& c) { c.effects.estimate_noise = EstimateNoiseEffect{0.0}; },
                      false},
        NeutralEffect{"device_speeds",
                      [](SimConfig& c) {
                        c.effects.device_speeds = true;
                        c.cluster.speeds = {1, 1, 1, 1};
                      },
                      false}),
    [](const testing::TestParamInfo<NeutralEffect>& p) { return std::string(p.param.name); });

TEST(Simulate, ImageTransferCompositingAndBroadcastOnlyLengthenTheFrame) {
  SimConfig c = small_config();
  c.effects.image_transfer = ImageTransferEffect{};
  c.effects.compositing = CompositingEffect{};
  c.effects.timing_broadcast = TimingBroadcastEffect{};
  const RunResult base = run(small_config()), r = run(c);
  expect_same_render(base, r);
  for (const FrameRecord& f : r.frames) {
    EXPECT_GT(f.frame_ms, f.max_render_ms);
    EXPECT_GT(f.bytes_moved, 0);
  }
  EXPECT_EQ(r.effects, (std::vector<std::string>{"render", "image_transfer", "compositing", "timing_broadcast"}));
}

TEST(Simulate, TheModelledSchedulerTimeDelaysTheFrameByItsJobs) {
  SimConfig c = small_config();
  c.effects.scheduler_time = SchedulerTimeEffect{false, 1000.0};  // 1 µs per job
  const RunResult base = run(small_config()), r = run(c);
  expect_same_render(base, r);
  for (const FrameRecord& f : r.frames) EXPECT_NEAR(f.frame_ms, f.max_render_ms + f.jobs * 1e-3, 1e-9);
  EXPECT_TRUE(r.reproducible);
}

TEST(Simulate, AMeasuredSchedulerTimeIsFlaggedNotReproducible) {
  SimConfig c = small_config();
  c.effects.scheduler_time = SchedulerTimeEffect{true, 0};
  const RunResult r = run(c);
  EXPECT_FALSE(r.reproducible);
  for (const FrameRecord& f : r.frames) EXPECT_GE(f.frame_ms, f.max_render_ms);
}

TEST(Simulate, ADeviceOfSpeedTwoRendersInHalfTheTime) {
  SimConfig slow = small_config();
  slow.cluster.devices = 1;
  slow.cluster.memory_mib = {4};  // holds all 27 bricks
  slow.policy.variant = PolicyVariant::no_split;
  SimConfig fast = slow;
  fast.effects.device_speeds = true;
  fast.cluster.speeds = {2.0};
  const RunResult a = run(slow), b = run(fast);
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    // Each of the 27 job times is rounded to the nanosecond on its own.
    EXPECT_NEAR(b.frames[f].device_render_ms[0], a.frames[f].device_render_ms[0] / 2, 27 * 1e-6);
  }
}

TEST(Simulate, EstimateNoiseChangesTheEstimatesButNotTheTrueCosts) {
  SimConfig c = small_config();
  c.policy.variant = PolicyVariant::no_split;  // the same jobs every frame, whatever the estimates
  SimConfig noisy = c;
  noisy.effects.estimate_noise = EstimateNoiseEffect{0.5};
  const RunResult a = run(c), b = run(noisy);
  bool some_schedule_differs = false;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    // The total rendered is the sum of the true costs: the same whoever renders what.
    const auto total = [](const FrameRecord& r) {
      return std::accumulate(r.device_render_ms.begin(), r.device_render_ms.end(), 0.0);
    };
    EXPECT_NEAR(total(a.frames[f]), total(b.frames[f]), 1e-9);
    if (f > 0 && a.frames[f].lower_bound_ms != b.frames[f].lower_bound_ms) some_schedule_differs = true;
  }
  EXPECT_TRUE(some_schedule_differs);
  // Another seed, other noise.
  noisy.seed = 2;
  const RunResult other = run(noisy);
  EXPECT_NE(other.frames[3].lower_bound_ms, b.frames[3].lower_bound_ms);
}

TEST(Simulate, ABrickNoDeviceHoldsIsAnErrorWithoutUpload) {
  SimConfig c = small_config();
  c.cluster.devices = 2;  // 26 slots for 27 bricks
  try {
    (void)run(c);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("held by no device"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("cluster.memory_mib", 0), 0u) << e.what();
  }
}

TEST(Simulate, WithBrickUploadABrickNoDeviceHoldsIsUploadedEveryFrame) {
  SimConfig c = small_config();
  c.cluster.devices = 2;
  c.effects.brick_upload = BrickUploadEffect{5.0};
  const RunResult r = run(c);
  ASSERT_EQ(r.metrics.frames, 12);
  const std::int64_t brick_bytes = 34 * 34 * 34 * 2;
  for (const FrameRecord& f : r.frames) {
    // The upload's bytes move every frame, and the frame waits at least for C plus the transfer.
    EXPECT_GE(f.bytes_moved, brick_bytes);
    EXPECT_GE(f.frame_ms, 5.0 + 0.05 + static_cast<double>(brick_bytes) * 8e-6);
  }
}

// --- validation ----------------------------------------------------------------------------------------------------

struct BadConfig {
  const char* field;
  void (*spoil)(SimConfig&);
};

class Validation : public testing::TestWithParam<BadConfig> {};

TEST_P(Validation, AnInconsistentConfigurationIsRefusedNamingTheField) {
  SimConfig c = small_config();
  GetParam().spoil(c);
  try {
    (void)run(c);
    FAIL() << "expected std::invalid_argument for " << GetParam().field;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(std::string(GetParam().field) + ":", 0), 0u) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fields, Validation,
    testing::Values(BadConfig{"cluster.speeds",
                              [](SimConfig& c) {
                                c.cluster.speeds = {1, 2, 3};
                              }},
                    BadConfig{"cluster.speeds[1]",
                              [](SimConfig& c) {
                                c.cluster.speeds = {1, 0, 1, 1};
                              }},
                    BadConfig{"cluster.memory_mib",
                              [](SimConfig& c) {
                                c.cluster.memory_mib = {1, 1};
                              }},
                    BadConfig{"cluster.memory_mib", [](SimConfig& c) { c.cluster.reserve_mib = 1; }},
                    BadConfig{"cluster.devices", [](SimConfig& c) { c.cluster.devices = 0; }},
                    BadConfig{"cluster.network.bandwidth_gbps",
                              [](SimConfig& c) { c.cluster.network.bandwidth_gbps = 0; }},
                    BadConfig{"cluster.network.latency_us", [](SimConfig& c) { c.cluster.network.latency_us = -1; }},
                    BadConfig{"scene.image", [](SimConfig& c) { c.scene.image_width = 0; }},
                    BadConfig{"scene.image", [](SimConfig& c) { c.scene.image_height = -3; }},
                    BadConfig{"scene.step", [](SimConfig& c) { c.scene.step = 0; }},
                    BadConfig{"scene.fov_deg", [](SimConfig& c) { c.scene.fov_y_deg = 180; }},
                    BadConfig{"scene.brick_size", [](SimConfig& c) { c.scene.brick_size = 0; }},
                    BadConfig{"scene.volume",
                              [](SimConfig& c) {
                                c.scene.volume = {96, 0, 96};
                              }},
                    BadConfig{"policy.r_ms", [](SimConfig& c) { c.policy.r_ms = -1; }},
                    BadConfig{"policy.min_edge", [](SimConfig& c) { c.policy.limits.min_edge = 0; }},
                    BadConfig{"camera.frames", [](SimConfig& c) { c.camera.frames = 0; }},
                    BadConfig{"camera.max_distance", [](SimConfig& c) { c.camera.max_distance = 0.5; }},
                    BadConfig{"camera.max_step", [](SimConfig& c) { c.camera.max_step = 0; }},
                    BadConfig{"costs.subsample", [](SimConfig& c) { c.costs.subsample = 0; }},
                    BadConfig{"costs.alpha", [](SimConfig& c) { c.costs.coefficients.alpha = -1; }},
                    BadConfig{"costs.trace", [](SimConfig& c) { c.costs.source = CostSourceKind::trace; }},
                    BadConfig{"effects.image_transfer.compositor",
                              [](SimConfig& c) {
                                c.effects.image_transfer = ImageTransferEffect{16, 4};
                              }},
                    BadConfig{"effects.estimate_noise.relative_sigma",
                              [](SimConfig& c) { c.effects.estimate_noise = EstimateNoiseEffect{-0.1}; }}));

TEST(Validation, TheSpeedListMessageSaysHowManyValuesWereExpected) {
  SimConfig c = small_config();
  c.cluster.devices = 8;
  c.cluster.speeds = {1, 2, 3};
  try {
    validate_config(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "cluster.speeds: expected 8 values, got 3");
  }
}

// --- policy names ------------------------------------------------------------------------------------------------

TEST(PolicyVariant, NamesRoundTrip) {
  for (const PolicyVariant v :
       {PolicyVariant::standard, PolicyVariant::cluster, PolicyVariant::no_redundancy,
        PolicyVariant::cluster_no_redundancy, PolicyVariant::no_split, PolicyVariant::cluster_no_split}) {
    EXPECT_EQ(parse_policy_variant(to_string(v)), v);
  }
  EXPECT_EQ(to_string(PolicyVariant::cluster_no_redundancy), "cluster-no-redundancy");
}

TEST(PolicyVariant, AnUnknownNameListsTheValidOnes) {
  try {
    (void)parse_policy_variant("clustered");
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    for (const char* n : {"standard", "cluster", "no-redundancy", "cluster-no-redundancy", "no-split",
                          "cluster-no-split", "clustered"}) {
      EXPECT_NE(m.find(n), std::string::npos) << m;
    }
  }
}

TEST(PolicyVariant, CrossesADistributionWithJobSplitting) {
  EXPECT_EQ(distribution_of(PolicyVariant::standard), DistributionVariant::standard);
  EXPECT_EQ(distribution_of(PolicyVariant::no_split), DistributionVariant::standard);
  EXPECT_EQ(distribution_of(PolicyVariant::cluster_no_split), DistributionVariant::cluster);
  EXPECT_EQ(distribution_of(PolicyVariant::no_redundancy), DistributionVariant::no_redundancy);
  EXPECT_EQ(distribution_of(PolicyVariant::cluster_no_redundancy), DistributionVariant::cluster_no_redundancy);
  EXPECT_TRUE(splits_jobs(PolicyVariant::cluster_no_redundancy));
  EXPECT_FALSE(splits_jobs(PolicyVariant::no_split));
  EXPECT_FALSE(splits_jobs(PolicyVariant::cluster_no_split));
}

TEST(EffectsParams, ListsTheEnabledEffectsRenderFirstInAFixedOrder) {
  EffectsParams e;
  EXPECT_EQ(e.enabled(), std::vector<std::string>{"render"});
  e.device_speeds = true;
  e.compositing = CompositingEffect{};
  e.image_transfer = ImageTransferEffect{};
  EXPECT_EQ(e.enabled(), (std::vector<std::string>{"render", "image_transfer", "compositing", "device_speeds"}));
}

}  // namespace
}  // namespace brickyard
