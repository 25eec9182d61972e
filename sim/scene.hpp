#pragma once
// The plain configuration of one simulation point and what a run returns. experiments/ fills these from JSON and
// the command line; sim/ never sees JSON.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/baseline.hpp"
#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/cost_model.hpp"
#include "core/distribution.hpp"
#include "core/job_tree.hpp"
#include "core/scheduler.hpp"
#include "sim/cost_presets.hpp"
#include "sim/frame_engine.hpp"
#include "sim/network.hpp"
#include "sim/scene_geometry.hpp"

namespace brickyard {

// Table 1's six variants: a distribution variant crossed with job splitting on or off.
enum class PolicyVariant { standard, cluster, no_redundancy, cluster_no_redundancy, no_split, cluster_no_split };
PolicyVariant parse_policy_variant(std::string_view name);  // throws std::invalid_argument listing the names
std::string_view to_string(PolicyVariant v);
DistributionVariant distribution_of(PolicyVariant v);
bool splits_jobs(PolicyVariant v);

struct ClusterParams {
  int devices{8};
  std::vector<std::int64_t> memory_mib{1024};  // one value for all devices, or one per device
  std::int64_t reserve_mib{128};               // per device, kept for images and the runtime
  std::vector<double> speeds;                  // empty: all 1; else one per device (render time = cost / speed)
  NetworkParams network;
};

struct PolicyParams {
  PolicyVariant variant{PolicyVariant::standard};
  double r_ms{cost_model_spec(CostModelPreset::fitted).r_ms};  // Eq. 2's lower bound on a job's estimated cost
  SplitLimits limits{};
  SchedulerKind scheduler{SchedulerKind::greedy};
  // What an established renderer would do instead of the paper's scheme (core/baseline.hpp); none: the paper's.
  // A baseline replaces variant, the job trees and the scheduler (replicated keeps variant's distribution).
  BaselineKind baseline{BaselineKind::none};
  double equalizer_damping{0.5};  // Equalizer's default: each bound moves half way to the ideal cut per frame
};

// The ladder of cost sources, cheapest to richest (sim/rung_costs.hpp, sim/model_trace.hpp): no rays; rays counted;
// rays through the volume's opacity with early ray termination; the measured trace.
enum class CostSourceKind { closed_form, model, content, trace };

struct ContentVolume;  // sim/rung_costs.hpp

struct CostParams {
  CostSourceKind source{CostSourceKind::model};
  // source == trace: the costs; source == content: the trace whose header describes the volume, transfer function
  // and early ray termination to integrate.
  std::string trace_path;
  CostModelPreset model{CostModelPreset::fitted};  // the preset selected; coefficients and policy.r_ms start from it
  CostCoefficients coefficients{cost_model_spec(CostModelPreset::fitted).coefficients};
  int subsample{32};    // model and content: trace every subsample-th pixel per axis
  int cell{16};         // content: the opacity grid's cell edge in voxels
  int cell_samples{2};  // content: voxels evaluated per cell edge (cell_samples³ per cell)
  // content: the volume itself, resolved from trace_path's header by the caller (experiments/); null otherwise.
  std::shared_ptr<const ContentVolume> content;
  // A trace to compare every job's cost with (RunMetrics::job_error_*); empty: none, nothing is looked up.
  std::string reference_path;
};

// Effects a scene may list; `render` is always on. Each carries its own parameters.
struct ImageTransferEffect {
  int bytes_per_pixel{16};  // RGBA fp32 sub-images
  int compositor{0};        // device id of the compositing node
  int compositors{1};       // direct send: regions composited on nodes compositor, compositor + 1, … (mod devices)
};
struct CompositingEffect {
  double ns_per_pixel_layer{0.4};  // time to blend one pixel of one sub-image at the compositor
};
struct TimingBroadcastEffect {
  int bytes_per_job{16};
};
struct SchedulerTimeEffect {
  bool measured{false};   // true: wall time of the real scheduler call (not reproducible); false: the model
  double ns_per_job{50};  // model: fixed cost per scheduled job
};
struct BrickUploadEffect {
  double constant_ms{100};  // C: a fixed cost for a brick no device holds, plus its transfer over the network
};
struct EstimateNoiseEffect {
  double relative_sigma{0.05};  // each estimate multiplied by (1 + sigma·N(0,1)), clamped at 0
};

struct EffectsParams {
  std::optional<ImageTransferEffect> image_transfer;
  std::optional<CompositingEffect> compositing;
  std::optional<TimingBroadcastEffect> timing_broadcast;
  std::optional<SchedulerTimeEffect> scheduler_time;
  std::optional<BrickUploadEffect> brick_upload;
  std::optional<EstimateNoiseEffect> estimate_noise;
  bool device_speeds{false};  // apply ClusterParams::speeds to render times (and to the scheduler's cost model)
  // Names of the effects that are on, "render" first, in a fixed order.
  [[nodiscard]] std::vector<std::string> enabled() const;
};

// The paper's setup, and what it leaves open. SimConfig{} is the scene of Table 1's point "Standard, 8 devices": a
// 1024³ 16-bit volume in 352³ bricks (27), 1 GiB devices keeping 128 MiB for images and the runtime (10 bricks
// each), a 1024² image, 5000 frames of the Sec. 6 camera path. Its costs and r are the fitted preset's (a measured
// GPU, sim/cost_presets.hpp); use_cost_model(c, CostModelPreset::gtx285) makes it the paper's point, with r = 5 ms
// (Sec. 5.1). The other free parameters were chosen once, for these reasons, before comparing with Table 1, and are
// not tuned per finding:
//   scene.fov_y_deg = 30     a common default view angle of scientific viewers (ParaView's, VTK's camera).
//   camera.max_distance = 2  diagonals from the centre. The near end of the eye's range touches the volume (the
//                            path keeps it outside); at the far end the whole volume (bounding sphere of radius
//                            diag/2) fits the 30° view, which needs 1 / (2 sin 15°) = 1.93 diagonals: the path spans
//                            close-ups to the whole data set, as an interactive session does. The paper states no
//                            distance, and Table 1's findings depend on it (experiments/README.md, "Where the findings
//                            hold"), so the value was then checked by one disclosed fit, not by hand: at fov 30°, the
//                            camera distance that minimises the mean over 10 camera paths (2000 frames each) of each
//                            path's mean relative error of the 10 Table 1 ratios, over 1.4 … 3.0 diagonals. The
//                            minimum is 2.0 (9.0% ± 1.5%; 1.8 gives 9.3%, 2.4 9.4%, 1.4 13.0%, 3.0 10.2%), so the
//                            value stays. The field of view is not fitted beside it: distance and view angle act
//                            together through the volume's size on screen, and along that ridge the objective is
//                            flat within its interval (the regime map). The paper experiments run every point on 10
//                            camera paths of 5000 frames (camera.seeds): single paths do not converge (ibid.).
//   scene.step = 1 voxel     one sample per voxel along the ray, the usual rate of GPU raycasters of the time.
//   costs.subsample = 32     measured against subsample 1 on frames 0, 1000, …, 4000 of the path: whole-brick costs
//                            within 0.2% (median; 95th percentile 0.7%), boxes 4–6 levels deep within 1.1% (95th
//                            percentile 4.5%); the 12 Table 1 metrics move by at most 0.2% from subsample 8 to 32
//                            (1000 frames). Precomputing 5000 frames takes 0.5–0.9 s on the 2-core machine, against
//                            2.7 s at subsample 16 and 7.4 s at 8.
// The camera paths experiments/ repeats a point over, to report a mean and its spread (simulate() runs one path,
// camera.seed's): `count` seeds camera.seed, camera.seed + 1, …, or the seeds of a non-empty `list`.
struct CameraSeeds {
  int count{1};
  std::vector<std::uint64_t> list;
};

struct SimConfig {
  SceneParams scene;
  ClusterParams cluster;
  PolicyParams policy;
  CameraPathParams camera{.max_distance = 2.0};  // camera.volume is overwritten with scene.volume
  CameraSeeds camera_seeds;                      // experiments/ only
  CostParams costs;
  EffectsParams effects;
  std::uint64_t seed{1};  // distribution and effect noise; the camera path has its own seed in camera.seed
};

// Selects a preset: costs.model, costs.coefficients and policy.r_ms all become the preset's.
void use_cost_model(SimConfig& config, CostModelPreset preset);

// Throws std::invalid_argument naming the field by its experiment-schema key (experiments/README.md: "cluster.speeds:
// expected 8 values, got 3"; an element as "cluster.speeds[2]") for a configuration no run can use: sizes < 1, list
// lengths against the device count, a memory without room for one brick, a non-positive step or bandwidth, an effect
// parameter out of range. simulate() calls it; checks that need a file (a trace that does not match the scene) happen
// in simulate().
void validate_config(const SimConfig& config);

// Where a frame's end-to-end time goes, in ms; the parts add up to the frame time (sim/frame_engine.hpp defines
// them: FrameBreakdown). In RunMetrics, the means over frames.
struct FrameTimeParts {
  double schedule_ms{0};
  double render_ms{0};
  double upload_wait_ms{0};
  double transfer_ms{0};
  double composite_ms{0};
  double broadcast_ms{0};
};

struct FrameRecord {
  std::int32_t frame{0};
  std::vector<double> device_render_ms;  // per device: sum of its jobs' render times
  double max_render_ms{0};
  double min_render_ms{0};
  double frame_ms{0};  // end to end: from schedule start to composited image and broadcast done
  std::int32_t jobs{0};
  std::int32_t splits{0};
  std::int32_t merges{0};
  std::int64_t bytes_moved{0};
  std::int64_t events{0};
  double lower_bound_ms{0};      // the scheduler's lower bound on the makespan from the estimates
  double scheduler_ms{0};        // the scheduler_time effect's delay before rendering (0 when it is off)
  std::int32_t bricks_moved{0};  // lpt: bricks that changed device this frame
  FrameTimeParts parts;          // frame_ms, part by part
};

struct RunMetrics {
  double mean_max_render_ms{0};
  double mean_min_render_ms{0};
  double mean_frame_ms{0};
  double redundancy{0};
  double jobs_per_frame{0};
  double bytes_moved_per_frame{0};   // network bytes per frame: sub-images, timing broadcasts, uploads, migrations
  double mean_scheduler_ms{0};       // the scheduler_time effect's delay per frame
  double bricks_moved_per_frame{0};  // lpt's migrations
  FrameTimeParts frame_parts;        // means over frames; they add up to mean_frame_ms
  std::int64_t frames{0};
  std::int64_t events{0};
  double sim_wall_s{0};    // wall time of the whole point (less reading costs.reference_path, which only compares)
  double setup_wall_s{0};  // of which before the first frame: distribution, costs (model or trace), path
  // With costs.reference_path: |cost − reference| / reference over every job of every frame whose reference cost is
  // > 0 (median, 95th percentile, count); count 0 without a reference.
  double job_error_median{0};
  double job_error_p95{0};
  std::int64_t job_errors{0};
};

struct RunResult {
  RunMetrics metrics;
  std::vector<FrameRecord> frames;  // filled when RunOptions::keep_frames
  Distribution distribution;
  OptimizeStats listing2;            // how Listing 2 ended: converged, cut at its work budget, or not run (its table)
  std::vector<std::string> effects;  // enabled effect names
  bool reproducible{true};           // false when a measured wall time entered the results (scheduler_time.measured)
  std::vector<EngineTraceEvent> trace;  // the events of RunOptions::trace_frame, when asked for and simulated
};

struct RunOptions {
  bool keep_frames{true};
  // Called after each frame with (frames done, frames total); return false to stop early (SIGINT).
  std::function<bool(std::int64_t, std::int64_t)> progress;
  std::int32_t trace_frame{-1};  // >= 0: record that frame's events into RunResult::trace
};

}  // namespace brickyard
