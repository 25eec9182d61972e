// The paper's Table 1 findings, checked on the shipped experiments/table1.json (the analytic cost model's gtx285
// preset and the camera regime the file states) over kSeeds camera paths of kFrames frames: every point of the file
// is run as the file says, only on shorter paths. Each finding is asserted on the mean over the seeds and on a
// majority of the seeds, or, where it does not reproduce, pinned in the direction it misses with the reason. The
// findings are computed here from the cells, independently of experiments/table1.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "core/trace.hpp"
#include "experiments/config.hpp"
#include "experiments/runner.hpp"

namespace brickyard {
namespace {

using Cells = std::map<std::pair<PolicyVariant, int>, double>;  // (variant, devices) → mean max render ms

struct SeedCells {
  std::vector<Cells> per_seed;
  Cells mean;
};

constexpr int kFrames = 1000;
constexpr int kSeeds = 6;

SeedCells run_table1(const std::vector<std::string>& sets, const char* file = "table1.json") {
  Experiment e = load_experiment(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/" + file);
  for (const auto& s : sets) apply_set(e, parse_set_option(s));
  const std::vector<Point> points = expand_points(e);
  RunnerOptions options;
  options.threads = 2;
  const std::vector<PointResult> results = run_points(points, options);
  SeedCells cells;
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_TRUE(results[i].finished);
    const auto key = std::make_pair(points[i].config.policy.variant, points[i].config.cluster.devices);
    cells.mean[key] = results[i].result.metrics.mean_max_render_ms;
    cells.per_seed.resize(results[i].per_seed.size());
    for (std::size_t k = 0; k < results[i].per_seed.size(); ++k) {
      cells.per_seed[k][key] = results[i].per_seed[k].metrics.mean_max_render_ms;
    }
  }
  EXPECT_EQ(cells.mean.size(), 12u) << "table1.json must cross 6 variants with 8 and 4 devices";
  return cells;
}

const std::string kFramesSet = "camera.frames=" + std::to_string(kFrames);
const std::string kSeedsSet = "camera.seeds=" + std::to_string(kSeeds);

const SeedCells& shipped() {
  static const SeedCells cells = run_table1({kFramesSet, kSeedsSet});
  return cells;
}

double ratio(const Cells& c, PolicyVariant v, int devices) {
  return c.at({v, devices}) / c.at({PolicyVariant::standard, devices});
}

constexpr PolicyVariant kAll[] = {PolicyVariant::standard,      PolicyVariant::cluster,
                                  PolicyVariant::no_redundancy, PolicyVariant::cluster_no_redundancy,
                                  PolicyVariant::no_split,      PolicyVariant::cluster_no_split};

// The five findings, as the experiments README states them.
bool standard_best_8(const Cells& c) {
  return std::all_of(std::begin(kAll), std::end(kAll), [&](PolicyVariant v) { return ratio(c, v, 8) >= 0.98; });
}
bool no_redundancy_slower_8(const Cells& c) { return ratio(c, PolicyVariant::no_redundancy, 8) >= 1.15; }
bool no_split_slower_8(const Cells& c) { return ratio(c, PolicyVariant::no_split, 8) >= 1.15; }
bool superlinear_4_to_8(const Cells& c) {
  return c.at({PolicyVariant::standard, 4}) / c.at({PolicyVariant::standard, 8}) >= 2.0;
}
bool alike_at_4(const Cells& c) {
  return std::fabs(ratio(c, PolicyVariant::no_redundancy, 4) - 1) <= 0.05 &&
         std::fabs(ratio(c, PolicyVariant::no_split, 4) - 1) <= 0.05;
}

int seeds_holding(bool (*finding)(const Cells&)) {
  const SeedCells& s = shipped();
  return static_cast<int>(std::count_if(s.per_seed.begin(), s.per_seed.end(), finding));
}

// The paper's Table 1, for the ratio error (Frey & Ertl 2011, Table 1, ms).
const Cells& paper() {
  static const Cells cells{{{PolicyVariant::standard, 8}, 55.5},
                           {{PolicyVariant::standard, 4}, 122.9},
                           {{PolicyVariant::cluster, 8}, 58.6},
                           {{PolicyVariant::cluster, 4}, 140.8},
                           {{PolicyVariant::no_redundancy, 8}, 74.6},
                           {{PolicyVariant::no_redundancy, 4}, 122.6},
                           {{PolicyVariant::cluster_no_redundancy, 8}, 85.2},
                           {{PolicyVariant::cluster_no_redundancy, 4}, 141.5},
                           {{PolicyVariant::no_split, 8}, 75.2},
                           {{PolicyVariant::no_split, 4}, 123.2},
                           {{PolicyVariant::cluster_no_split, 8}, 68.2},
                           {{PolicyVariant::cluster_no_split, 4}, 142.2}};
  return cells;
}

double ratio_error(const Cells& c) {
  double sum = 0;
  int n = 0;
  for (PolicyVariant v : kAll) {
    if (v == PolicyVariant::standard) continue;
    for (int d : {8, 4}) {
      sum += std::fabs(ratio(c, v, d) / ratio(paper(), v, d) - 1);
      ++n;
    }
  }
  return sum / n;
}

TEST(Table1Findings, TheRunCoversEveryCameraSeed) {
  ASSERT_EQ(shipped().per_seed.size(), static_cast<std::size_t>(kSeeds));
  // The mean cells are the seeds' mean (the aggregate the summary reports).
  const Cells& m = shipped().mean;
  for (const auto& [key, value] : m) {
    double sum = 0;
    for (const Cells& c : shipped().per_seed) sum += c.at(key);
    EXPECT_NEAR(value, sum / kSeeds, 1e-9 * value);
  }
}

// The paper's "Standard is the best variant at 8 devices" holds here only in part, and the tests say which part.
// Redundancy is what pays: Standard is faster than both variants without it. Job splitting barely pays with the
// model's uniform brick costs: Standard's ~106 jobs a frame against No Job Split's 27 add per-job and per-ray
// overheads that eat what the finer balancing wins (on 2026-12-20, 1000 frames: Standard 61.89 ms, No Job Split
// 61.50 ms, Brick Cluster 62.19 ms). So which of them is fastest is not asserted, only that Standard is within 2% of
// the fastest variant.
TEST(Table1Findings, AtEightDevicesStandardIsWithinTwoPercentOfTheFastestOnTheSeedMeanAndOnMostSeeds) {
  EXPECT_TRUE(standard_best_8(shipped().mean));
  EXPECT_GT(2 * seeds_holding(standard_best_8), kSeeds);
}

TEST(Table1Findings, AtFourDevicesRedundancyAndSplittingChangeLittleOnTheSeedMeanAndOnMostSeeds) {
  EXPECT_TRUE(alike_at_4(shipped().mean));
  EXPECT_GT(2 * seeds_holding(alike_at_4), kSeeds);
}

TEST(Table1Findings, AtEightDevicesStandardIsFasterThanBothVariantsWithoutRedundancyOnTheMeanAndOnMostSeeds) {
  const auto faster = [](const Cells& c) {
    return ratio(c, PolicyVariant::no_redundancy, 8) > 1.0 && ratio(c, PolicyVariant::cluster_no_redundancy, 8) > 1.0;
  };
  EXPECT_TRUE(faster(shipped().mean));
  const auto& seeds = shipped().per_seed;
  EXPECT_GT(2 * std::count_if(seeds.begin(), seeds.end(), faster), static_cast<std::ptrdiff_t>(seeds.size()));
}

TEST(Table1Findings, AtEightDevicesBrickClusterAndNoRedundancyIsTheSlowest) {
  const Cells& c = shipped().mean;
  for (PolicyVariant v : kAll) {
    if (v != PolicyVariant::cluster_no_redundancy) {
      EXPECT_GT(c.at({PolicyVariant::cluster_no_redundancy, 8}), c.at({v, 8})) << to_string(v);
    }
  }
}

TEST(Table1Findings, BrickClusteringHurtsMoreAtFourDevicesThanAtEight) {
  // The paper: "the negative effect of brick clustering is worse with few than with many nodes".
  const Cells& c = shipped().mean;
  EXPECT_GT(ratio(c, PolicyVariant::cluster, 4), ratio(c, PolicyVariant::cluster, 8));
  EXPECT_GT(ratio(c, PolicyVariant::cluster_no_split, 4), 1.0);
}

TEST(Table1Findings, TheRatioErrorStaysWithinItsMeasuredBound) {
  // Measured with these settings (2026-12-20): 7.6% on the seed-mean cells, 10.7% +- 5.9% per path (6 seeds).
  const SeedCells& s = shipped();
  EXPECT_LT(ratio_error(s.mean), 0.10);
  double sum = 0;
  for (const Cells& c : s.per_seed) sum += ratio_error(c);
  EXPECT_LT(sum / kSeeds, 0.14);
}

// No Redundancy at 8 devices: on the mean over the paths it is 25% slower than Standard (the paper: 34%), but on most
// single paths less than 15%: one path in six (seed 2) is far above the others, and 5000-frame paths give 1.186 +-
// 0.051 over 10 seeds, 4 of them >= 1.15 (experiments/README.md). The finding depends on the path, so the test pins
// both halves: the mean holds, a majority of paths does not.
TEST(Table1Findings, AtEightDevicesNoRedundancyIsSlowerOnTheSeedMeanButNotOnMostSinglePaths) {
  EXPECT_TRUE(no_redundancy_slower_8(shipped().mean));
  EXPECT_LE(2 * seeds_holding(no_redundancy_slower_8), kSeeds);
}

// No Job Split at 8 devices does not reproduce in the fitted regime (the paper: +36%; ours +11% on these paths, +5% on
// 10 paths of 5000 frames, no path >= 15%). With the volume 2 diagonals away, a 30-degree view rarely has one brick
// hold most of a frame's cost, which is what makes an unsplit brick the bottleneck. Closer cameras bring it
// (Table1RegimeFindings below), at the price of the 4-device findings.
TEST(Table1Findings, AtEightDevicesNoJobSplitIsNotFifteenPercentSlowerOnTheMeanNorOnMostPaths) {
  EXPECT_FALSE(no_split_slower_8(shipped().mean));
  EXPECT_LE(2 * seeds_holding(no_split_slower_8), kSeeds);
}

// Standard's speed-up from 4 to 8 devices is linear, not the paper's 2.21: 2.016 on these paths, 1.996 +- 0.024 on
// 10 paths of 5000 frames. The model's per-job and per-ray overheads (gamma, beta) make Standard's ~105 jobs per frame
// at 8 devices more work than its 27 bricks at 4; without them it is super-linear (the test after next).
TEST(Table1Findings, StandardSpeedsUpAboutTwofoldFromFourToEightDevicesNotTheSuperLinearTwoPointTwo) {
  const Cells& c = shipped().mean;
  const double speedup = c.at({PolicyVariant::standard, 4}) / c.at({PolicyVariant::standard, 8});
  EXPECT_GT(speedup, 1.9);
  EXPECT_LT(speedup, 2.1);
}

// The overheads' share, pinned: with beta = gamma = 0 (samples only) on the same paths all five findings hold on the
// mean (No Redundancy 1.33 on 6 of 6 paths, speed-up 2.13 on 6 of 6), No Job Split only on the mean (1.195, 2 of 6).
TEST(Table1Findings, WithoutPerJobAndPerRayOverheadsAllFiveFindingsHoldOnTheSeedMean) {
  const SeedCells s = run_table1({kFramesSet, kSeedsSet, "costs.beta=0", "costs.gamma=0"});
  EXPECT_TRUE(standard_best_8(s.mean));
  EXPECT_TRUE(no_redundancy_slower_8(s.mean));
  EXPECT_TRUE(no_split_slower_8(s.mean));
  EXPECT_TRUE(superlinear_4_to_8(s.mean));
  EXPECT_TRUE(alike_at_4(s.mean));
  EXPECT_EQ(std::count_if(s.per_seed.begin(), s.per_seed.end(), superlinear_4_to_8), kSeeds);
  EXPECT_EQ(std::count_if(s.per_seed.begin(), s.per_seed.end(), no_redundancy_slower_8), kSeeds);
}

// Where the 8-device findings live: with the eye at most 1 diagonal from the centre (the volume fills the view), No
// Redundancy and No Job Split are slower than Standard by more than 15% on every path, but at 4 devices No Redundancy
// is no longer within 5% of Standard on most paths: the regime trades the 8-device findings for the 4-device one.
TEST(Table1RegimeFindings, CloseCamerasBringTheEightDeviceFindingsAndLoseTheFourDeviceOne) {
  const SeedCells s = run_table1({kFramesSet, kSeedsSet, "camera.max_distance=1.0"});
  EXPECT_EQ(std::count_if(s.per_seed.begin(), s.per_seed.end(), no_redundancy_slower_8), kSeeds);
  EXPECT_EQ(std::count_if(s.per_seed.begin(), s.per_seed.end(), no_split_slower_8), kSeeds);
  EXPECT_FALSE(alike_at_4(s.mean));
  EXPECT_LE(2 * std::count_if(s.per_seed.begin(), s.per_seed.end(), alike_at_4), kSeeds);
}

// The same findings with job costs measured by the CUDA raycaster (data/trace-352.bytrace, NVIDIA H100, the whole
// 5000-frame path): experiments/table1-trace.json as shipped, on the trace's one camera path.
// The cells of a trace's Table 1 file as shipped, run once per file.
const Cells& trace_table1(const std::string& file) {
  static std::map<std::string, Cells> cache;
  auto it = cache.find(file);
  if (it == cache.end()) it = cache.emplace(file, run_table1({}, file.c_str()).mean).first;
  return it->second;
}

const Cells& measured() { return trace_table1("table1-trace.json"); }

TEST(Table1TraceFindings, AtEightDevicesStandardIsWithinTwoPercentOfTheFastestVariant) {
  EXPECT_TRUE(standard_best_8(measured()));
}

// Brick Cluster & No Redundancy is slower at 8 devices than every other variant.
void expect_cluster_no_redundancy_slowest_8(const Cells& c) {
  for (PolicyVariant v : kAll) {
    if (v != PolicyVariant::cluster_no_redundancy) {
      EXPECT_GT(c.at({PolicyVariant::cluster_no_redundancy, 8}), c.at({v, 8})) << to_string(v);
    }
  }
}

TEST(Table1TraceFindings, AtEightDevicesBrickClusterAndNoRedundancyIsTheSlowest) {
  expect_cluster_no_redundancy_slowest_8(measured());
}

TEST(Table1TraceFindings, AtFourDevicesNoRedundancyAndNoJobSplitAreWithinFivePercentOfStandard) {
  EXPECT_TRUE(alike_at_4(measured()));
}

// In the paper's regime on a current GPU (data/trace-352-2704.bytrace, NVIDIA H100 at 2704², where a brick holds 72
// per-job overheads against the paper's 82): experiments/table1-trace-2704.json as shipped, the trace's one path.
// experiments/README.md, "Table 1 in the paper's regime": splitting costs time there (No Job Split 0.921 × Standard
// at 8 devices), No Redundancy ties Standard (1.002), and only the 4-device finding holds.
const Cells& papers_regime() { return trace_table1("table1-trace-2704.json"); }

TEST(Table1PapersRegimeTraceFindings, AtEightDevicesNoJobSplitIsFasterThanStandardSoStandardIsNotTheFastest) {
  const Cells& c = papers_regime();
  EXPECT_LT(ratio(c, PolicyVariant::no_split, 8), 0.95);
  EXPECT_FALSE(standard_best_8(c));
}

TEST(Table1PapersRegimeTraceFindings, AtEightDevicesNoRedundancyTiesStandardInsteadOfBeingFifteenPercentSlower) {
  EXPECT_NEAR(ratio(papers_regime(), PolicyVariant::no_redundancy, 8), 1.0, 0.05);
}

TEST(Table1PapersRegimeTraceFindings, BrickClusterAndNoRedundancyIsTheSlowestAtEightAndTheFourDeviceFindingHolds) {
  const Cells& c = papers_regime();
  expect_cluster_no_redundancy_slowest_8(c);
  EXPECT_TRUE(alike_at_4(c));
  EXPECT_LT(c.at({PolicyVariant::standard, 4}) / c.at({PolicyVariant::standard, 8}), 1.9);  // measured 1.781
}

// With 256³ bricks in the paper's regime (data/trace-256-2704.bytrace, NVIDIA H100 at 2704², the image and card of
// data/trace-352-2704.bytrace, where a brick holds 35 per-job overheads against the paper's 256³ bricks' 46):
// experiments/table1-trace-256-2704.json as shipped, the trace's one path. experiments/README.md, "Table 1 in the
// paper's regime": at 8 devices Standard splits the 64 bricks into 72 jobs a frame, No Job Split is 0.982 × Standard
// and No Redundancy 0.994; at 4 devices Eq. 2's threshold (total / (devices · 2²), about 0.57 ms) lies above every
// brick, so nothing splits.
const Cells& papers_regime_256() { return trace_table1("table1-trace-256-2704.json"); }

TEST(Table1PapersRegime256TraceFindings, AtEightDevicesNeitherRedundancyNorSplittingPays) {
  const Cells& c = papers_regime_256();
  EXPECT_LT(ratio(c, PolicyVariant::no_split, 8), 1.0);
  // Standard still counts as the fastest on this path, by 0.002 above the finding's 0.98 (0.9813 on the float16
  // capture, 0.9819 on the committed log8 copy; data/README.md): 2 of 5 findings hold here, 1 of 5 over 10 paths.
  EXPECT_TRUE(standard_best_8(c));
  EXPECT_NEAR(ratio(c, PolicyVariant::no_redundancy, 8), 1.0, 0.03);
  expect_cluster_no_redundancy_slowest_8(c);
}

TEST(Table1PapersRegime256TraceFindings, AtFourDevicesNoBrickSplitsSoEveryVariantRendersAsItsNoSplitTwin) {
  const Cells& c = papers_regime_256();
  // The same jobs on the same devices: equal, not only close.
  EXPECT_EQ(c.at({PolicyVariant::no_split, 4}), c.at({PolicyVariant::standard, 4}));
  EXPECT_EQ(c.at({PolicyVariant::cluster_no_split, 4}), c.at({PolicyVariant::cluster, 4}));
  EXPECT_TRUE(alike_at_4(c));
  EXPECT_LT(c.at({PolicyVariant::standard, 4}) / c.at({PolicyVariant::standard, 8}), 2.0);  // measured 1.928
}

// The paper's text under Table 1: at 8 devices Standard renders 1.32× slower with 256³ bricks than with 352³ (73
// against 55.5 ms), and the two are about equal under No Redundancy. On the H100's traces at 2704² (the same image,
// card and kernel for both sizes) the penalty is gone at 8 devices (measured: Standard 0.996×, No Redundancy 0.987×)
// and left at 4, where nothing splits and the 64 smaller jobs do more work (1.078×).
TEST(Table1PapersRegime256TraceFindings, AtEightDevicesSmallBricksCostAboutAsMuchAsLargeOnTheSameImage) {
  const Cells& small = papers_regime_256();
  const Cells& large = papers_regime();
  const auto against_large = [&](PolicyVariant v, int devices) {
    return small.at({v, devices}) / large.at({v, devices});
  };
  EXPECT_NEAR(against_large(PolicyVariant::standard, 8), 1.0, 0.03);
  EXPECT_NEAR(against_large(PolicyVariant::no_redundancy, 8), 1.0, 0.03);
  EXPECT_GT(against_large(PolicyVariant::standard, 4), 1.04);
}

// Fig. 8: the previous frame's measured render time predicts the next frame's "within a few percent".
TEST(Table1TraceFindings, ThePreviousFramePredictsTheNextFramesTotalWithinAFewPercent) {
  const Trace t = read_trace(std::string(BRICKYARD_SOURCE_DIR) + "/data/trace-352.bytrace");
  std::vector<double> change;
  double previous = 0;
  for (std::int32_t f = 0; f < t.frames; ++f) {
    double total = 0;  // whole bricks: the first box of every brick is the brick itself
    for (std::size_t b = 0; b + 1 < t.brick_offset.size(); ++b)
      total += t.cost(f, static_cast<std::size_t>(t.brick_offset[b]));
    if (f > 0) change.push_back(std::abs(total / previous - 1));
    previous = total;
  }
  std::sort(change.begin(), change.end());
  EXPECT_LT(change[change.size() / 2], 0.02);
  EXPECT_LT(change[change.size() * 95 / 100], 0.05);
}

}  // namespace
}  // namespace brickyard
