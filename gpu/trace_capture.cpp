#include "gpu/trace_capture.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>

#include "core/job_tree.hpp"

namespace brickyard::gpu {

void CpuJobTimer::time(const Camera& cam, std::span<const JobSpec> jobs, std::span<float> ms_out) {
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const SubImage sub = rc_->render_job(cam, jobs[i], settings_, Precision::single);
    const auto t1 = std::chrono::steady_clock::now();
    ms_out[i] = std::chrono::duration<float, std::milli>(t1 - t0).count();
  }
}

TraceLayout trace_layout(const BrickGrid& grid, int max_depth, const SplitLimits& limits) {
  TraceLayout l;
  std::vector<std::vector<std::size_t>> per_brick;
  l.brick_offset.push_back(0);
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    std::vector<std::size_t> ids;
    for (const JobBox& j : reachable_boxes(grid, BrickId(b), max_depth, limits)) {  // already in trace order
      ids.push_back(l.boxes.size());
      l.boxes.push_back(j);
    }
    per_brick.push_back(std::move(ids));
    l.brick_offset.push_back(static_cast<std::int32_t>(l.boxes.size()));
  }
  for (std::size_t i = 0;; ++i) {
    bool any = false;
    for (const auto& ids : per_brick) {
      if (i < ids.size()) {
        l.timing_order.push_back(ids[i]);
        any = true;
      }
    }
    if (!any) break;
  }
  return l;
}

Trace capture_trace(const CaptureParams& params, JobTimer& timer) {
  Trace trace;
  trace.header = params.header;
  trace.header.camera.volume = trace.header.volume;
  const TraceHeader& h = trace.header;
  const BrickGrid grid(h.volume, h.brick_size);
  TraceLayout layout = trace_layout(grid, h.max_depth, h.limits);
  trace.boxes = std::move(layout.boxes);
  trace.brick_offset = std::move(layout.brick_offset);
  trace.poses = camera_path(h.camera);
  trace.frames = static_cast<std::int32_t>(trace.poses.size());
  std::vector<JobSpec> jobs;
  for (const std::size_t i : layout.timing_order)
    jobs.push_back({trace.boxes[i].brick, job_voxels(grid, trace.boxes[i])});
  std::vector<float> ms(jobs.size());
  trace.cost_ms.resize(static_cast<std::size_t>(trace.frames) * trace.boxes.size());
  for (int w = 0; w < params.warmup_frames; ++w) {
    timer.time(make_camera(trace.poses[0], h.fov_y_deg, h.image_width, h.image_height), jobs, ms);
  }
  const auto start = std::chrono::steady_clock::now();
  for (std::int32_t f = 0; f < trace.frames; ++f) {
    if (params.time_limit_s > 0 && f > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > params.time_limit_s) {
      trace.frames = f;
      trace.header.camera.frames = f;
      trace.poses.resize(static_cast<std::size_t>(f));
      trace.cost_ms.resize(static_cast<std::size_t>(f) * trace.boxes.size());
      break;
    }
    const Camera cam =
        make_camera(trace.poses[static_cast<std::size_t>(f)], h.fov_y_deg, h.image_width, h.image_height);
    timer.time(cam, jobs, ms);
    float* row = trace.cost_ms.data() + static_cast<std::size_t>(f) * trace.boxes.size();
    for (std::size_t j = 0; j < jobs.size(); ++j) row[layout.timing_order[j]] = ms[j];
    if (params.progress) params.progress(f + 1, trace.frames);
  }
  return trace;
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace brickyard::gpu
