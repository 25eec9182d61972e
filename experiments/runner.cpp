#include "experiments/runner.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "sim/simulator.hpp"

namespace brickyard {

std::vector<std::size_t> points_of_rank(std::size_t point_count, int rank, int ranks) {
  std::vector<std::size_t> mine;
  for (auto p = static_cast<std::size_t>(rank); p < point_count; p += static_cast<std::size_t>(ranks)) {
    mine.push_back(p);
  }
  return mine;
}

std::vector<PointResult> run_points(const std::vector<Point>& points, const RunnerOptions& options,
                                    const std::vector<std::size_t>* only) {
  std::vector<PointResult> results(points.size());
  std::vector<std::size_t> order;
  if (only != nullptr) {
    order = *only;
  } else {
    order.resize(points.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  }
  std::int64_t total_frames = 0;
  for (const std::size_t i : order) total_frames += points[i].config.camera.frames;

  CostCache cache;
  std::mutex mutex;  // serialises the callbacks
  std::atomic<std::size_t> next{0};
  std::atomic<std::int64_t> frames_done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;

  auto worker = [&] {
    for (std::size_t k = next++; k < order.size() && !failed; k = next++) {
      const std::size_t i = order[k];
      if (options.stop_requested && options.stop_requested()) return;
      bool stopped = false;
      std::int64_t seen = 0;
      RunOptions run;
      run.keep_frames = options.keep_frames;
      run.trace_frame = options.trace_frame;
      run.progress = [&](std::int64_t done, std::int64_t) {
        const std::int64_t all = frames_done += done - seen;
        seen = done;
        if (options.on_progress) {
          const std::lock_guard lock(mutex);
          options.on_progress(all, total_frames);
        }
        stopped = failed || (options.stop_requested && options.stop_requested());
        return !stopped;
      };
      try {
        RunResult r = simulate(points[i].config, run, &cache);
        if (stopped) return;
        results[i].result = std::move(r);
        results[i].finished = true;
        if (options.on_point_done) {
          const std::lock_guard lock(mutex);
          options.on_point_done(i, results[i].result);
        }
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!failed.exchange(true)) error = std::current_exception();
        return;
      }
    }
  };

  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, options.threads)),
                                                    std::max<std::size_t>(1, order.size()));
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::jthread> pool;
    pool.reserve(threads);
    for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
  }
  if (error) std::rethrow_exception(error);
  return results;
}

}  // namespace brickyard
