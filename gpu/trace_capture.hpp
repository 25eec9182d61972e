#pragma once
// Trace capture: walk core's camera path, and in every frame time every job box the split rule can reach within
// K levels (reachable_boxes, all tie orders; the whole bricks are the roots) with a JobTimer.
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/camera.hpp"
#include "core/trace.hpp"
#include "gpu/cpu_raycaster.hpp"
#include "gpu/raycaster.hpp"
#include "gpu/render.hpp"

namespace brickyard::gpu {

// Times jobs from one camera: ms_out[i] for jobs[i].
class JobTimer {
 public:
  virtual ~JobTimer() = default;
  virtual void time(const Camera& cam, std::span<const JobSpec> jobs, std::span<float> ms_out) = 0;
};

// The GPU: CUDA events around each job (Raycaster::time_jobs).
class GpuJobTimer final : public JobTimer {
 public:
  explicit GpuJobTimer(Raycaster& rc) : rc_(&rc) {}
  void time(const Camera& cam, std::span<const JobSpec> jobs, std::span<float> ms_out) override {
    rc_->time_jobs(cam, jobs, ms_out);
  }

 private:
  Raycaster* rc_;
};

// The CPU reference (single precision), timed with the host's steady clock: for small tests and machines without a
// GPU. Its times say nothing about a GPU.
class CpuJobTimer final : public JobTimer {
 public:
  CpuJobTimer(const CpuRaycaster& rc, RenderSettings settings) : rc_(&rc), settings_(std::move(settings)) {}
  void time(const Camera& cam, std::span<const JobSpec> jobs, std::span<float> ms_out) override;

 private:
  const CpuRaycaster* rc_;
  RenderSettings settings_;
};

struct CaptureParams {
  // Everything the trace's header says; header.camera.volume is overwritten with header.volume.
  TraceHeader header;
  int warmup_frames{3};  // renders of frame 0, untimed, before the first timed frame
  // Stop after the frame that passes this many seconds of capture (0: no limit); the trace then holds the path's
  // first frames, and its header says how many.
  double time_limit_s{0};
  // Called after every frame with (frames done, frames total).
  std::function<void(int, int)> progress;
  // A capture of the same header cut off earlier (by its time limit, or a checkpoint of a lost one), to continue: its
  // frames are kept and timing starts at the next, so the finished trace is the one a capture in one go would have
  // measured. Its boxes and poses must be this capture's (TraceError otherwise; check resume_mismatch first).
  const Trace* resume{nullptr};
  // Called with the trace of the frames captured so far (header.camera.frames and frames cut to them) after the
  // frame that ends each checkpoint_s seconds of capture (0: after every frame), so that a lost machine loses at most
  // that much of it; never when null, nor after the last frame.
  std::function<void(const Trace&)> checkpoint;
  double checkpoint_s{60};
};

// The first field in which a trace's header differs from the one a capture would write, as "key: A in the trace, B
// now", ignoring what may differ between the parts of one capture: the date, the command line and the frame count
// (which must not be more than now). nullopt when the trace can be continued by this capture.
std::optional<std::string> resume_mismatch(const TraceHeader& earlier, std::int32_t earlier_frames,
                                           const TraceHeader& now);

// The boxes of every brick (reachable_boxes with max_depth = header.max_depth and header.limits), and the order in
// which a frame times them: round robin over the bricks (the i-th box of every brick, then the (i+1)-th), so
// consecutive jobs never share a brick and none finds its data left in the cache by the job before, as in a
// renderer that works through many bricks.
struct TraceLayout {
  std::vector<JobBox> boxes;
  std::vector<std::int32_t> brick_offset;
  std::vector<std::size_t> timing_order;  // indices into boxes
};
TraceLayout trace_layout(const BrickGrid& grid, int max_depth, const SplitLimits& limits);

Trace capture_trace(const CaptureParams& params, JobTimer& timer);

// ISO 8601 UTC time of now, e.g. "2026-12-13T22:30:00Z".
std::string utc_now();

}  // namespace brickyard::gpu
