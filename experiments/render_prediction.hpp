#pragma once
// The simulator's prediction of a real distributed render (brickyard render) from the job times that render
// measured: the measured times become an in-memory trace (each frame's jobs at their measured time, every other box
// of the frame 0, as no job of the frame asks for it), and simulate() replays the same scene on it with the effects
// the real run has: image transfer of every sub-image to the compositing rank, compositing, the broadcast of job
// times, the scheduler's own run time, over the network as measured. The prediction thus tests replay, scheduling,
// transfer and compositing models, not the cost model. No MPI here: brickyard render calls it on the compositing
// rank, and the tests call it directly.
#include <cstdint>
#include <span>
#include <vector>

#include "core/job_tree.hpp"
#include "core/trace.hpp"
#include "sim/scene.hpp"

namespace brickyard {

// One frame's jobs, in the job forest's leaf order, with their measured render times in ms.
struct MeasuredFrame {
  std::vector<JobBox> boxes;
  std::vector<float> ms;
};

// What the real run's transport and compositor were measured to do.
struct MeasuredEffects {
  NetworkParams network;         // ping-pong between the compositing rank and another rank
  int compositor{0};             // the compositing rank
  double ns_per_pixel_layer{0};  // compositing time over layer pixels, over the whole run
  int bytes_per_pixel{16};       // RGBA fp32 sub-images
  int bytes_per_job{4};          // one float32 time per job in the broadcast
  bool network_effects{true};    // false for one rank: nothing is sent
};

// The trace of `frames` for the scene and camera path of `config`: every box reachable within policy.max_depth
// (trace_box_less order), cost 0 except each frame's jobs. Throws std::invalid_argument for a job box the split rule
// cannot reach, or a negative or non-finite time.
Trace measured_trace(const SimConfig& config, std::span<const MeasuredFrame> frames);

// The point's configuration replaying that trace (costs.trace `trace_name`) for frames.size() frames with the
// measured effects; the scene's own effects are replaced by them.
SimConfig prediction_config(const SimConfig& config, std::int32_t frames, const MeasuredEffects& effects,
                            const std::string& trace_name);

// simulate() of prediction_config on measured_trace.
RunResult predict(const SimConfig& config, std::span<const MeasuredFrame> frames, const MeasuredEffects& effects);

}  // namespace brickyard
