#pragma once
// Runs the points of an experiment: on up to `threads` threads, one CostCache shared by all points, results in point
// order and identical whatever the thread count (each point is one deterministic simulate() call).
#include <cstdint>
#include <functional>
#include <vector>

#include "experiments/config.hpp"
#include "sim/scene.hpp"

namespace brickyard {

struct PointResult {
  bool finished{false};  // false: stopped before its last frame, or never started
  RunResult result;
};

struct RunnerOptions {
  int threads{2};
  bool keep_frames{false};       // per-frame records (for frames.csv)
  std::int32_t trace_frame{-1};  // >= 0: every point records that frame's events (RunResult::trace)
  // Called after every frame, serialised, with the frames done over all points and their total.
  std::function<void(std::int64_t done, std::int64_t total)> on_progress;
  // Called, serialised, when a point has finished.
  std::function<void(std::size_t point, const RunResult& result)> on_point_done;
  // Polled after every frame: true stops every point after the frame in flight (SIGINT).
  std::function<bool()> stop_requested;
};

// Runs the points whose indices are in `only` (every point when null); the others come back unfinished.
std::vector<PointResult> run_points(const std::vector<Point>& points, const RunnerOptions& options,
                                    const std::vector<std::size_t>* only = nullptr);

// The indices of the points this process runs when `ranks` processes share the sweep: static round robin.
std::vector<std::size_t> points_of_rank(std::size_t point_count, int rank, int ranks);

}  // namespace brickyard
