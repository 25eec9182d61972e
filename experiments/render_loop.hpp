#pragma once
// The real distributed renderer of the paper's scheme (brickyard render): one MPI rank per device of the cluster.
// Every rank computes the distribution, holds (generates) only its own bricks, and every frame computes the same job
// trees and schedule from the previous frame's measured job times (with sim/frame_schedule.hpp, as simulate() does,
// so that the simulator's replay of those times schedules alike), checks that schedule's hash against every other
// rank's, renders its jobs in schedule order and sends each sub-image to the compositing rank without blocking
// (MPI_Isend) while it renders the next; the compositing rank blends them in visibility order. The times are then
// shared by every rank (MPI_Iallgatherv, one float per job). One rank without MPI is the same loop with nothing sent.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/distribution.hpp"
#include "experiments/render_options.hpp"
#include "experiments/render_prediction.hpp"
#include "gpu/image.hpp"
#include "sim/scene.hpp"

namespace brickyard {

// A fault to inject, for the tests: on `rank` at the start of `frame`, an error (an exception, as any failure in a
// rank), a death (the process kills itself with SIGKILL) or another schedule (the rank plans the frame from other
// estimates than the rest: its last job's estimate raised above the sum of all, so that its schedule hash differs).
struct RenderFault {
  enum class Kind { error, kill, hash };
  int rank{0};
  std::int32_t frame{0};
  Kind kind{Kind::error};
};

struct RenderFrameResult {
  std::int32_t frame{0};
  std::vector<double> device_render_ms;  // per rank: the sum of its jobs' measured times
  // Per rank: wall time from its start of rendering (the schedules compared) to its last job's end. Above the
  // render time by what passes between its jobs (sends posted, and the OS running other processes meanwhile).
  std::vector<double> device_span_ms;
  double max_render_ms{0}, min_render_ms{0};
  double frame_ms{0};         // at the compositing rank: schedule start to composited image and all times shared
  double schedule_ms{0};      // of which the compositing rank's job trees, schedule and hash exchange
  double composite_ms{0};     // of which blending at the compositing rank
  double receive_wait_ms{0};  // of which waiting, after its own jobs, for the last sub-image
  double times_wait_ms{0};    // of which waiting, after compositing, for every rank's job times
  std::int64_t layer_pixels{0};
  std::int32_t jobs{0}, splits{0}, merges{0};
  std::uint64_t schedule_hash{0};  // equal on every rank (checked before rendering)
};

struct RenderSetup {
  SimConfig config;  // the experiment's one point
  RenderOptions options;
  std::optional<RenderFault> fault;
  // Called on the compositing rank after each frame, with the composited image.
  std::function<void(const RenderFrameResult&, const gpu::Image&)> on_frame;
};

// A rank's bricks do not fit its memory: found on every rank alike before anything is generated or read.
struct MemoryRefusal {
  std::string message;  // one line naming the rank
};

struct RenderResult {
  bool compositor{false};  // this rank composited (and holds the results below)
  std::vector<RenderFrameResult> frames;
  std::vector<MeasuredFrame> measured;
  MeasuredEffects effects;
  Distribution distribution;
  OptimizeStats listing2;
  std::string backend;  // "cpu" or "gpu: NAME (GPU k of n)"
  double wall_s{0};
  std::optional<MemoryRefusal> refused;  // set (on every rank) when nothing was rendered
};

// The compositing rank: the image_transfer effect's compositor when the scene lists it, else 0.
int compositing_rank(const SimConfig& config);

// Throws std::invalid_argument naming the key for a configuration the real renderer cannot run: an invalid one
// (validate_config), effects it does not have (brick_upload, device_speeds, estimate_noise), or a device count that
// is not `ranks`.
void check_renderable(const SimConfig& config, int ranks);

// A schedule hash as frames.csv and the messages print it: 16 hex digits.
std::string hash_text(std::uint64_t hash);

// The message for ranks whose schedule hashes (hashes[rank]) differ on `frame`: the ranks grouped by hash, the
// largest group (ties: the one with the lowest rank) named as the one the others differ from, e.g. "frame 3: rank 2
// (hash 00000000000000ff) computed another schedule than ranks 0, 1 (hash 0000000000000a0b)".
std::string schedule_mismatch(std::int32_t frame, std::span<const std::uint64_t> hashes);

// Runs the render on this rank (`rank` of `ranks`, which must equal cluster.devices). MPI must be initialised when
// ranks > 1. Throws std::invalid_argument for a configuration the real renderer cannot run (effects it does not
// have: brick_upload, device_speeds, estimate_noise) and std::runtime_error for a schedule hash that differs between
// ranks, on every rank with the same message (schedule_mismatch).
RenderResult render_distributed(const RenderSetup& setup, int rank, int ranks);

}  // namespace brickyard
