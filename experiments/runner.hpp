#pragma once
// Runs the points of an experiment: on up to `threads` threads, one CostCache shared by all points, results in point
// order and identical whatever the thread count (each point is one deterministic simulate() call).
#include <cstdint>
#include <functional>
#include <vector>

#include "experiments/config.hpp"
#include "sim/scene.hpp"

namespace brickyard {

// A point runs once per camera seed (Point::camera_seeds). `result` is their aggregate: every metric the mean over
// the seeds, the rest (distribution, Listing 2, effects) the first seed's, which the camera path does not change;
// its frames stay in per_seed.
struct PointResult {
  bool finished{false};  // false: some seed stopped before its last frame, or never started
  RunResult result;
  std::vector<RunResult> per_seed;  // in the order of Point::camera_seeds
};

// A point's runs, one per camera seed: per_seed, or `result` alone for a PointResult that has no per_seed (one made
// by hand, from a single run).
std::vector<const RunResult*> seed_runs(const PointResult& r);

// The aggregate of one point's runs over its camera seeds (PointResult::result); `per_seed` must not be empty.
RunResult aggregate_seeds(const std::vector<RunResult>& per_seed);

struct RunnerOptions {
  int threads{2};
  bool keep_frames{false};       // per-frame records (for frames.csv)
  std::int32_t trace_frame{-1};  // >= 0: every point records that frame's events (RunResult::trace)
  // Called after every frame, serialised, with the frames done over all points and seeds and their total.
  std::function<void(std::int64_t done, std::int64_t total)> on_progress;
  // Called, serialised, when a point has finished on every camera seed (with the aggregate).
  std::function<void(std::size_t point, const PointResult& result)> on_point_done;
  // Polled after every frame: true stops every point after the frame in flight (SIGINT).
  std::function<bool()> stop_requested;
};

// Runs the points whose indices are in `only` (every point when null); the others come back unfinished.
std::vector<PointResult> run_points(const std::vector<Point>& points, const RunnerOptions& options,
                                    const std::vector<std::size_t>* only = nullptr);

// The indices of the points this process runs when `ranks` processes share the sweep: static round robin.
std::vector<std::size_t> points_of_rank(std::size_t point_count, int rank, int ranks);

}  // namespace brickyard
