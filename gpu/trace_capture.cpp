#include "gpu/trace_capture.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <iomanip>
#include <sstream>
#include <type_traits>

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
  std::int32_t first = 0;
  if (params.resume != nullptr) {
    const Trace& earlier = *params.resume;
    if (earlier.boxes != trace.boxes || earlier.frames > trace.frames) {
      throw TraceError("the trace to continue has other boxes or more frames than this capture");
    }
    for (std::int32_t f = 0; f < earlier.frames && !earlier.poses.empty(); ++f) {
      if (!(earlier.poses[static_cast<std::size_t>(f)] == trace.poses[static_cast<std::size_t>(f)])) {
        throw TraceError("the trace to continue has another camera in frame " + std::to_string(f));
      }
    }
    std::copy(earlier.cost_ms.begin(), earlier.cost_ms.end(), trace.cost_ms.begin());
    first = earlier.frames;
  }
  const auto cut_to = [&](Trace& t, std::int32_t f) {
    t.frames = f;
    t.header.camera.frames = f;
    t.poses.resize(static_cast<std::size_t>(f));
    t.cost_ms.resize(static_cast<std::size_t>(f) * t.boxes.size());
  };
  for (int w = 0; w < params.warmup_frames && first < trace.frames; ++w) {
    timer.time(make_camera(trace.poses[0], h.fov_y_deg, h.image_width, h.image_height), jobs, ms);
  }
  const auto start = std::chrono::steady_clock::now();
  auto last_checkpoint = start;
  for (std::int32_t f = first; f < trace.frames; ++f) {
    const auto now = std::chrono::steady_clock::now();
    if (params.time_limit_s > 0 && f > first &&
        std::chrono::duration<double>(now - start).count() > params.time_limit_s) {
      cut_to(trace, f);
      break;
    }
    if (params.checkpoint && f > first &&
        std::chrono::duration<double>(now - last_checkpoint).count() >= params.checkpoint_s) {
      Trace partial = trace;
      cut_to(partial, f);
      params.checkpoint(partial);
      last_checkpoint = std::chrono::steady_clock::now();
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

std::optional<std::string> resume_mismatch(const TraceHeader& a, std::int32_t earlier_frames, const TraceHeader& b) {
  const auto text = [](const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) {
      return v;
    } else if constexpr (std::is_same_v<std::decay_t<decltype(v)>, Extent3>) {
      return std::to_string(v.x) + "x" + std::to_string(v.y) + "x" + std::to_string(v.z);
    } else {
      std::ostringstream out;
      out << std::setprecision(17) << v;
      return out.str();
    }
  };
  std::optional<std::string> differs;
  const auto check = [&](const char* key, const auto& x, const auto& y) {
    if (!differs && !(x == y)) differs = std::string(key) + ": " + text(x) + " in the trace, " + text(y) + " now";
  };
  check("gpu", a.gpu, b.gpu);
  check("driver", a.driver, b.driver);
  check("cuda", a.cuda, b.cuda);
  check("volume_source", a.volume_source, b.volume_source);
  check("transfer_function", a.transfer_function, b.transfer_function);
  check("renderer", a.renderer, b.renderer);
  check("volume", a.volume, b.volume);
  check("voxel_bytes", a.voxel_bytes, b.voxel_bytes);
  check("brick_size", a.brick_size, b.brick_size);
  check("image_width", a.image_width, b.image_width);
  check("image_height", a.image_height, b.image_height);
  check("fov_y_deg", a.fov_y_deg, b.fov_y_deg);
  check("step", a.step, b.step);
  check("camera.seed", a.camera.seed, b.camera.seed);
  check("camera.candidates", a.camera.candidates, b.camera.candidates);
  check("camera.max_distance", a.camera.max_distance, b.camera.max_distance);
  check("camera.max_step", a.camera.max_step, b.camera.max_step);
  check("max_depth", a.max_depth, b.max_depth);
  check("min_edge", a.limits.min_edge, b.limits.min_edge);
  if (!differs && earlier_frames > b.camera.frames) {
    differs =
        "frames: " + std::to_string(earlier_frames) + " in the trace, " + std::to_string(b.camera.frames) + " now";
  }
  return differs;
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
