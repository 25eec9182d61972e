#include "experiments/runner.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <map>
#include <mutex>
#include <thread>
#include <tuple>

#include "sim/simulator.hpp"

namespace brickyard {

std::vector<std::size_t> points_of_rank(std::size_t point_count, int rank, int ranks) {
  std::vector<std::size_t> mine;
  for (auto p = static_cast<std::size_t>(rank); p < point_count; p += static_cast<std::size_t>(ranks)) {
    mine.push_back(p);
  }
  return mine;
}

std::vector<const RunResult*> seed_runs(const PointResult& r) {
  std::vector<const RunResult*> runs;
  for (const RunResult& s : r.per_seed) runs.push_back(&s);
  if (runs.empty()) runs.push_back(&r.result);
  return runs;
}

RunResult aggregate_seeds(const std::vector<RunResult>& per_seed) {
  RunResult a;
  const RunResult& first = per_seed.front();
  a.distribution = first.distribution;
  a.listing2 = first.listing2;
  a.effects = first.effects;
  a.trace = first.trace;  // --trace-frame: the first camera path's frame
  const auto n = static_cast<double>(per_seed.size());
  RunMetrics& m = a.metrics;
  double frames = 0, events = 0;
  for (const RunResult& r : per_seed) {
    const RunMetrics& s = r.metrics;
    m.mean_max_render_ms += s.mean_max_render_ms / n;
    m.mean_min_render_ms += s.mean_min_render_ms / n;
    m.mean_frame_ms += s.mean_frame_ms / n;
    m.redundancy += s.redundancy / n;
    m.jobs_per_frame += s.jobs_per_frame / n;
    m.bytes_moved_per_frame += s.bytes_moved_per_frame / n;
    m.mean_scheduler_ms += s.mean_scheduler_ms / n;
    m.bricks_moved_per_frame += s.bricks_moved_per_frame / n;
    m.frame_parts.schedule_ms += s.frame_parts.schedule_ms / n;
    m.frame_parts.render_ms += s.frame_parts.render_ms / n;
    m.frame_parts.upload_wait_ms += s.frame_parts.upload_wait_ms / n;
    m.frame_parts.transfer_ms += s.frame_parts.transfer_ms / n;
    m.frame_parts.composite_ms += s.frame_parts.composite_ms / n;
    m.frame_parts.broadcast_ms += s.frame_parts.broadcast_ms / n;
    m.sim_wall_s += s.sim_wall_s / n;
    m.setup_wall_s += s.setup_wall_s / n;
    frames += static_cast<double>(s.frames);
    events += static_cast<double>(s.events);
    a.reproducible = a.reproducible && r.reproducible;
  }
  // Integers stay integers: the seeds' mean, rounded (the frame count is the same on every finished seed).
  m.frames = static_cast<std::int64_t>(frames / n + 0.5);
  m.events = static_cast<std::int64_t>(events / n + 0.5);
  // The per-job errors against costs.reference, where every seed has them: all the jobs compared, and the seeds'
  // mean median and 95th percentile (a reference trace pins its one camera path, so there is one seed in practice).
  if (std::all_of(per_seed.begin(), per_seed.end(), [](const RunResult& r) { return r.metrics.job_errors > 0; })) {
    for (const RunResult& r : per_seed) {
      m.job_errors += r.metrics.job_errors;
      m.job_error_median += r.metrics.job_error_median / n;
      m.job_error_p95 += r.metrics.job_error_p95 / n;
    }
  }
  return a;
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
  // One task per point and camera seed, seed by seed, so that the points running together share one path's and
  // scene's costs.
  struct Task {
    std::size_t point, seed;
    std::size_t group{0};  // the rank of its path and scene among the seed's, in order of first appearance (below)
  };
  std::vector<Task> tasks;
  std::size_t most_seeds = 0;
  for (const std::size_t i : order)
    most_seeds = std::max(most_seeds, std::max<std::size_t>(1, points[i].camera_seeds.size()));
  // The camera path a task runs on (its length aside: a shorter path is the start of the longer) and what else its
  // model costs depend on (the bricks, the image, the rays, the split limits): the costs are per path and scene, so
  // the tasks that share them run together, and a sweep of camera.seed or of scene.brick_size (or of another such
  // key) does not keep every path's or scene's costs at once. Within a seed, they run in the order they first appear.
  const auto group_of = [&](const Task& t) {
    const SimConfig& c = points[t.point].config;
    const std::uint64_t seed =
        points[t.point].camera_seeds.empty() ? c.camera.seed : points[t.point].camera_seeds[t.seed];
    return std::tuple(seed, c.camera.candidates, c.camera.max_distance, c.camera.max_step, c.scene.volume.x,
                      c.scene.volume.y, c.scene.volume.z, c.scene.brick_size, c.scene.image_width, c.scene.image_height,
                      c.scene.fov_y_deg, c.scene.step, c.costs.subsample, c.policy.limits.max_depth,
                      c.policy.limits.min_edge);
  };
  using GroupKey = decltype(group_of(Task{}));
  for (std::size_t k = 0; k < most_seeds; ++k) {
    const std::size_t first = tasks.size();
    std::map<GroupKey, std::size_t> appears;  // path and scene → its rank in order of first appearance
    for (const std::size_t i : order) {
      if (k >= std::max<std::size_t>(1, points[i].camera_seeds.size())) continue;
      Task t{i, k};
      t.group = appears.try_emplace(group_of(t), appears.size()).first->second;
      tasks.push_back(t);
    }
    std::stable_sort(tasks.begin() + static_cast<std::ptrdiff_t>(first), tasks.end(),
                     [](const Task& a, const Task& b) { return a.group < b.group; });
  }
  std::int64_t total_frames = 0;
  std::vector<std::size_t> seeds_left(points.size(), 0);
  for (const std::size_t i : order) {
    const std::size_t seeds = std::max<std::size_t>(1, points[i].camera_seeds.size());
    total_frames += points[i].config.camera.frames * static_cast<std::int64_t>(seeds);
    seeds_left[i] = seeds;
    results[i].per_seed.resize(seeds);
  }

  CostCache cache;
  std::mutex mutex;  // serialises the callbacks and seeds_left
  std::atomic<std::size_t> next{0};
  std::atomic<std::int64_t> frames_done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;

  // Seed by seed and group by group: the tasks of a few paths and scenes (as many as threads run, so that each may
  // have one) run together, then their model costs are released, so that memory holds that many groups' costs.
  std::size_t batch_end = 0;
  auto worker = [&] {
    for (std::size_t t = next++; t < batch_end && !failed; t = next++) {
      const std::size_t i = tasks[t].point;
      const std::size_t k = tasks[t].seed;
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
        SimConfig config = points[i].config;
        if (!points[i].camera_seeds.empty()) config.camera.seed = points[i].camera_seeds[k];
        RunResult r = simulate(config, run, &cache);
        if (stopped) return;
        const std::lock_guard lock(mutex);
        results[i].per_seed[k] = std::move(r);
        if (--seeds_left[i] == 0) {
          results[i].result = aggregate_seeds(results[i].per_seed);
          results[i].finished = true;
          if (options.on_point_done) options.on_point_done(i, results[i]);
        }
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!failed.exchange(true)) error = std::current_exception();
        return;
      }
    }
  };

  const auto max_threads = static_cast<std::size_t>(std::max(1, options.threads));
  for (std::size_t begin = 0; begin < tasks.size() && !failed;) {
    batch_end = begin;
    std::size_t groups = 0;
    while (batch_end < tasks.size() && tasks[batch_end].seed == tasks[begin].seed) {
      if (batch_end == begin || tasks[batch_end].group != tasks[batch_end - 1].group) {
        if (groups == max_threads) break;
        ++groups;
      }
      ++batch_end;
    }
    next = begin;
    const std::size_t threads = std::min<std::size_t>(max_threads, batch_end - begin);
    if (threads == 1) {
      worker();
    } else {
      std::vector<std::jthread> pool;
      pool.reserve(threads);
      for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
    }
    if (options.stop_requested && options.stop_requested()) break;
    if (batch_end < tasks.size()) cache.release_models();
    begin = batch_end;
  }
  if (error) std::rethrow_exception(error);
  for (PointResult& r : results) {
    if (!r.finished) r.per_seed.clear();
  }
  return results;
}

}  // namespace brickyard
