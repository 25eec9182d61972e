#include "sim/simulator.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

#include "core/number_text.hpp"
#include "core/rng.hpp"
#include "core/trace.hpp"
#include "sim/baseline_planner.hpp"
#include "sim/frame_engine.hpp"
#include "sim/frame_replay.hpp"
#include "sim/frame_schedule.hpp"
#include "sim/model_trace.hpp"
#include "sim/rung_costs.hpp"
#include "sim/trace_cost_source.hpp"

namespace brickyard {

namespace {

// Stream ids of Rng::stream(config.seed, id); the distribution takes config.seed itself.
constexpr std::uint64_t kNoiseStream = 1;
// Frames per unit of work when several threads compute an eager model together.
constexpr std::int32_t kChunkFrames = 25;

}  // namespace

// Costs shared by the points of an experiment. Entries are created under `mutex` and never removed; a model then
// computes each frame's costs for the first point that needs them and shares them (sim/model_trace.hpp ModelCosts).
struct CostCache::Impl {
  struct Model {
    ModelTraceParams params;
    std::unique_ptr<ModelCosts> costs;
    // An eager model's box frames, chunk by chunk.
    std::int32_t chunks{0};
    std::atomic<std::int32_t> next_chunk{0};
    std::mutex mutex;
    std::condition_variable finished;
    std::int32_t done_chunks{0};  // under mutex
    std::exception_ptr error;     // under mutex
  };
  struct Recorded {
    std::string path;
    Trace trace;
    std::unique_ptr<BoxIndex> index;
    std::vector<CameraPose> poses;
  };

  // A distribution (Listing 1 and 2) does not depend on the camera path: the runs of one point over several camera
  // seeds, and points that differ only in the path, the cost model or the policy's split settings, share it.
  struct Distributed {
    Extent3 volume;
    std::int64_t brick_size{0};
    DistributionParams params;
    Distribution distribution;
    OptimizeStats stats;
    std::once_flag once;
    std::exception_ptr error;
  };
  struct Grid {
    std::string key;
    Extent3 extent;
    int cell, samples, subsample;
    double step;
    std::shared_ptr<const OpacityGrid> grid;
  };
  struct Rung {
    CostParams costs;  // as the key: kind, coefficients, subsample, cell, content
    SimConfig scene;   // scene, camera and limits compared
    std::unique_ptr<RungCosts> costs_of;
  };

  std::mutex mutex;
  std::vector<std::unique_ptr<Model>> models;
  std::vector<std::unique_ptr<Recorded>> traces;
  std::vector<std::unique_ptr<Distributed>> distributions;

  // The distribution for `params` on `grid`: found, or computed once (other threads asking for it wait).
  const Distributed& distributed(const BrickGrid& grid, Extent3 volume, std::int64_t brick_size,
                                 const DistributionParams& params) {
    Distributed* d = nullptr;
    {
      const std::lock_guard lock(mutex);
      for (const auto& e : distributions) {
        const DistributionParams& p = e->params;
        if (e->volume == volume && e->brick_size == brick_size && p.capacity == params.capacity &&
            p.variant == params.variant && p.seed == params.seed && p.optimize == params.optimize &&
            p.optimize_options.rel_tolerance == params.optimize_options.rel_tolerance &&
            p.optimize_options.max_work == params.optimize_options.max_work &&
            p.optimize_options.max_table_entries == params.optimize_options.max_table_entries &&
            p.optimize_options.max_table_additions == params.optimize_options.max_table_additions) {
          d = e.get();
        }
      }
      if (d == nullptr) {
        auto e = std::make_unique<Distributed>();
        e->volume = volume;
        e->brick_size = brick_size;
        e->params = params;
        d = e.get();
        distributions.push_back(std::move(e));
      }
    }
    std::call_once(d->once, [&] {
      try {
        d->distribution = distribute(grid, d->params, &d->stats);
      } catch (...) {
        d->error = std::current_exception();
      }
    });
    if (d->error) std::rethrow_exception(d->error);
    return *d;
  }

  std::vector<Grid> grids;
  std::vector<std::unique_ptr<Rung>> rungs;

  // The opacity grid of a content volume, built on first use (while the cache is locked: the points that need it
  // wait for it, the others for the lock only briefly before and after). Each ray grid (subsample) builds its own, so
  // that the wall time of a rung's points holds all it costs, as a run of that rung alone would.
  std::shared_ptr<const OpacityGrid> grid(const ContentVolume& v, int cell, int samples, int subsample, double step) {
    for (const Grid& g : grids) {
      if (g.key == v.key && g.extent == v.extent && g.cell == cell && g.samples == samples &&
          g.subsample == subsample && g.step == step) {
        return g.grid;
      }
    }
    const int threads = static_cast<int>(std::max(1u, std::min(4u, std::thread::hardware_concurrency())));
    grids.push_back({v.key, v.extent, cell, samples, subsample, step,
                     std::make_shared<const OpacityGrid>(v, cell, samples, step, threads)});
    return grids.back().grid;
  }

  RungCosts& rung(const RungParams& params, const SimConfig& c) {
    const std::lock_guard lock(mutex);
    const auto path = [](const CameraPathParams& p) {
      return std::tuple(p.volume.x, p.volume.y, p.volume.z, p.frames, p.seed, p.candidates, p.max_distance, p.max_step);
    };
    const auto same = [&](const Rung& r) {
      const CostParams& a = r.costs;
      const CostParams& b = c.costs;
      const SimConfig& s = r.scene;
      return a.source == b.source && a.coefficients.alpha == b.coefficients.alpha &&
             a.coefficients.beta == b.coefficients.beta && a.coefficients.gamma == b.coefficients.gamma &&
             a.coefficients.delta == b.coefficients.delta &&
             (a.source == CostSourceKind::closed_form ||
              (a.subsample == b.subsample && a.cell == b.cell && a.cell_samples == b.cell_samples &&
               a.content->key == b.content->key)) &&
             s.scene.volume == c.scene.volume && s.scene.brick_size == c.scene.brick_size &&
             s.scene.image_width == c.scene.image_width && s.scene.image_height == c.scene.image_height &&
             s.scene.fov_y_deg == c.scene.fov_y_deg && s.scene.step == c.scene.step &&
             path(s.camera) == path(c.camera) && s.policy.limits.max_depth == c.policy.limits.max_depth &&
             s.policy.limits.min_edge == c.policy.limits.min_edge;
    };
    for (const auto& r : rungs) {
      if (same(*r)) return *r->costs_of;
    }
    RungParams p = params;
    if (p.kind == RungKind::content) {
      p.grid = grid(*c.costs.content, c.costs.cell, c.costs.cell_samples, c.costs.subsample, c.scene.step);
      p.stop_depth = termination_depth(c.costs.content->ert_opacity);
    }
    auto r = std::make_unique<Rung>();
    r->costs = c.costs;
    r->scene = c;
    r->costs_of = std::make_unique<RungCosts>(p);
    rungs.push_back(std::move(r));
    return *rungs.back()->costs_of;
  }

  // The model for `params`: found, or made. An eager model comes back with every box frame computed (by the threads
  // that ask for it meanwhile, chunk by chunk); any other computes its frames as the points ask for them.
  ModelCosts& model(const ModelTraceParams& params) {
    Model* m = nullptr;
    {
      const std::lock_guard lock(mutex);
      for (const auto& e : models) {
        if (same_model(e->params, params)) m = e.get();
      }
      if (m == nullptr) {
        auto e = std::make_unique<Model>();
        e->params = params;
        e->costs = std::make_unique<ModelCosts>(params);
        e->chunks = e->costs->eager() ? (e->costs->frames() + kChunkFrames - 1) / kChunkFrames : 0;
        m = e.get();
        models.push_back(std::move(e));
      }
    }
    for (std::int32_t c = m->next_chunk.fetch_add(1); c < m->chunks; c = m->next_chunk.fetch_add(1)) {
      std::exception_ptr error;
      try {
        m->costs->compute_box_frames(c * kChunkFrames, std::min(m->costs->frames(), (c + 1) * kChunkFrames));
      } catch (...) {
        error = std::current_exception();
      }
      const std::lock_guard lock(m->mutex);
      if (error && !m->error) m->error = error;
      if (++m->done_chunks == m->chunks) m->finished.notify_all();
    }
    std::unique_lock lock(m->mutex);
    m->finished.wait(lock, [&] { return m->done_chunks == m->chunks; });
    if (m->error) std::rethrow_exception(m->error);
    return *m->costs;
  }

  Recorded& recorded(const std::string& path) {
    const std::lock_guard lock(mutex);
    for (const auto& e : traces) {
      if (e->path == path) return *e;
    }
    auto e = std::make_unique<Recorded>();
    e->path = path;
    e->trace = read_trace(path);
    e->index = std::make_unique<BoxIndex>(e->trace);
    e->poses = camera_path(e->trace.header.camera);
    traces.push_back(std::move(e));
    return *traces.back();
  }
};

CostCache::CostCache() : impl_(std::make_unique<Impl>()) {}
void CostCache::release_models() {
  const std::lock_guard lock(impl_->mutex);
  impl_->models.clear();
}
CostCache::~CostCache() = default;

void CostCache::add_trace(const std::string& name, Trace trace) {
  auto e = std::make_unique<Impl::Recorded>();
  e->path = name;
  e->trace = std::move(trace);
  e->index = std::make_unique<BoxIndex>(e->trace);
  e->poses = camera_path(e->trace.header.camera);
  const std::lock_guard lock(impl_->mutex);
  for (const auto& t : impl_->traces) {
    if (t->path == name) throw std::invalid_argument("CostCache: a trace named " + name + " is registered already");
  }
  impl_->traces.push_back(std::move(e));
}

namespace {

// A recorded trace must have been captured for this scene and camera path.
void check_trace_matches(const Trace& trace, const SimConfig& c, const std::string& path) {
  if (const auto m = trace_mismatch(trace.header, trace.frames, c)) {
    throw std::invalid_argument(m->key + ": expected " + m->trace_value + " as in the trace " + path + ", got " +
                                m->value);
  }
  const BrickGrid grid(c.scene.volume, c.scene.brick_size);
  if (trace.brick_offset.size() != static_cast<std::size_t>(grid.brick_count()) + 1) {
    throw std::invalid_argument("costs.trace: " + path + " has boxes for " +
                                std::to_string(trace.brick_offset.size() - 1) + " bricks, the scene has " +
                                std::to_string(grid.brick_count()));
  }
}

double transfer_ms(std::int64_t bytes, const NetworkParams& network) {
  const NetworkParams n = effective_network(network);
  if (n.model == NetworkModel::off) return 0;
  return n.latency_us * 1e-3 + static_cast<double>(bytes) * 8.0 / (n.bandwidth_gbps * 1e6);
}

// The scheduler_time effect's delay before rendering: the measured wall time of the decision, or the model's time
// per decision (a job scheduled; for a baseline, what it decides per frame).
SimTime scheduler_delay(const EffectsParams& e, std::chrono::steady_clock::duration wall, std::int64_t decisions) {
  if (!e.scheduler_time) return SimTime::zero();
  if (e.scheduler_time->measured) {
    return SimTime::from_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(wall).count());
  }
  return SimTime::from_ns_rounded(e.scheduler_time->ns_per_job * static_cast<double>(decisions));
}

void add_parts(FrameBreakdown& sum, const FrameBreakdown& b) {
  sum.schedule += b.schedule;
  sum.render += b.render;
  sum.upload_wait += b.upload_wait;
  sum.transfer += b.transfer;
  sum.composite += b.composite;
  sum.broadcast += b.broadcast;
}

// The parts in ms, each divided by `frames` (1 for one frame's, the frame count for the means).
FrameTimeParts parts_ms(const FrameBreakdown& b, double frames) {
  const auto ms = [&](SimTime t) { return static_cast<double>(t.ns()) * 1e-6 / frames; };
  return {ms(b.schedule), ms(b.render), ms(b.upload_wait), ms(b.transfer), ms(b.composite), ms(b.broadcast)};
}

// The effects in engine units; the network's latency and bandwidth as the model sees them (after its factors),
// except for the reference, which applies its own.
EngineParams engine_params(const SimConfig& c) {
  const EffectsParams& e = c.effects;
  const NetworkParams& raw = c.cluster.network;
  const NetworkParams n = raw.model == NetworkModel::simgrid ? raw : effective_network(raw);
  EngineParams p;
  p.devices = c.cluster.devices;
  p.latency = SimTime::from_ns_rounded(n.latency_us * 1e3);
  p.bytes_per_ns = n.bandwidth_gbps / 8.0;
  p.network_model = n.model;
  p.flow_bytes_per_ns =
      n.model == NetworkModel::simgrid ? std::numeric_limits<double>::infinity() : flow_cap_gbps(raw) / 8.0;
  if (e.image_transfer) {
    p.image_transfer = true;
    p.compositor = e.image_transfer->compositor;
    p.compositors = e.image_transfer->compositors;
    p.bytes_per_pixel = e.image_transfer->bytes_per_pixel;
  }
  if (e.compositing) {
    p.compositing = true;
    p.ns_per_pixel_layer = e.compositing->ns_per_pixel_layer;
  }
  if (e.image_transfer && n.model == NetworkModel::off) p.image_transfer = false;  // arrives as it leaves
  if (e.timing_broadcast && n.model != NetworkModel::off) {
    p.timing_broadcast = true;
    p.bytes_per_job = e.timing_broadcast->bytes_per_job;
  }
  if (e.brick_upload) {
    p.brick_upload = true;
    p.upload_constant = SimTime::from_ms(e.brick_upload->constant_ms);
  }
  return p;
}

}  // namespace

ModelTraceParams model_trace_params(const SimConfig& config) {
  const SceneParams& scene = config.scene;
  ModelTraceParams mp{scene};
  mp.camera = config.camera;
  mp.camera.volume = scene.volume;
  mp.coefficients = config.costs.coefficients;
  mp.subsample = config.costs.subsample;
  mp.limits = config.policy.limits;
  return mp;
}

DistributionParams distribution_params(const SimConfig& config) {
  const ClusterParams& cluster = config.cluster;
  const std::int64_t brick_bytes =
      BrickGrid(config.scene.volume, config.scene.brick_size).max_device_bytes(config.scene.voxel_bytes);
  DistributionParams dp;
  dp.variant = distribution_of(config.policy.variant);
  dp.seed = config.seed;
  for (std::size_t d = 0; d < static_cast<std::size_t>(cluster.devices); ++d) {
    const std::int64_t memory = cluster.memory_mib.size() == 1 ? cluster.memory_mib[0] : cluster.memory_mib[d];
    dp.capacity.push_back(bricks_per_device(mib(memory), mib(cluster.reserve_mib), brick_bytes));
  }
  return dp;
}

RunResult simulate(const SimConfig& config_in, const RunOptions& options, CostCache* cache) {
  const auto wall_start = std::chrono::steady_clock::now();
  SimConfig config = config_in;
  config.camera.volume = config.scene.volume;
  validate_config(config);
  CostCache local_cache;
  CostCache::Impl& costs = (cache != nullptr ? *cache : local_cache).impl();

  const SceneParams& scene = config.scene;
  const ClusterParams& cluster = config.cluster;
  const EffectsParams& effects = config.effects;
  const int devices = cluster.devices;
  const auto device_count = static_cast<std::size_t>(devices);
  const BrickGrid grid(scene.volume, scene.brick_size);
  const std::int32_t bricks = grid.brick_count();

  const DistributionParams dp = distribution_params(config);
  RunResult result;
  const BaselineKind baseline = config.policy.baseline;
  std::optional<BaselinePlanner> planner;
  if (baseline == BaselineKind::none || baseline == BaselineKind::replicated) {
    const CostCache::Impl::Distributed& d = costs.distributed(grid, scene.volume, scene.brick_size, dp);
    result.distribution = d.distribution;
    result.listing2 = d.stats;
  }
  if (baseline != BaselineKind::none) {
    BaselineSetup setup{baseline, dp.capacity, {}, config.policy.equalizer_damping, config.seed, result.distribution};
    if (effects.device_speeds) setup.speeds = cluster.speeds;
    planner.emplace(grid, scene.voxel_bytes, std::move(setup));
    if (baseline != BaselineKind::replicated) {
      result.distribution = planner->distribution();
      result.listing2.converged = true;  // a baseline's own assignment: Listing 2 has nothing to do
    }
  }
  result.effects = effects.enabled();
  result.metrics.redundancy = redundancy_factor(result.distribution, bricks);
  std::vector<std::vector<DeviceId>> holders = holders_of(result.distribution, bricks);
  const int copies = max_copies(result.distribution, bricks);
  std::int64_t unheld_bytes = 0;
  for (std::int32_t b = 0; b < bricks; ++b) {
    if (!holders[static_cast<std::size_t>(b)].empty()) continue;
    if (planner) {
      throw std::invalid_argument("cluster.memory_mib: brick " + std::to_string(b) + " is held by no device under " +
                                  "policy.baseline " + std::string(to_string(baseline)) +
                                  " (baselines need room for every brick; brick_upload does not apply)");
    }
    if (!effects.brick_upload) {
      throw std::invalid_argument(
          "cluster.memory_mib: brick " + std::to_string(b) + " is held by no device (the devices hold " +
          std::to_string(static_cast<std::int64_t>(result.metrics.redundancy * bricks + 0.5)) + " bricks in all, for " +
          std::to_string(bricks) + "); give the devices more memory or list the brick_upload effect");
    }
    unheld_bytes = std::max(unheld_bytes, grid.device_bytes(BrickId(b), scene.voxel_bytes));
  }

  // Costs: the model's (shared through the cache) or a recorded trace's.
  SplitLimits limits = config.policy.limits;
  std::unique_ptr<CostSource> source;
  ModelCostSource* model = nullptr;  // source, when it is the model's
  const std::vector<CameraPose>* poses = nullptr;
  if (config.costs.source == CostSourceKind::model) {
    ModelCosts& m = costs.model(model_trace_params(config));
    auto model_source = std::make_unique<ModelCostSource>(m);
    model = model_source.get();
    source = std::move(model_source);
    poses = &m.poses();
  } else if (config.costs.source == CostSourceKind::closed_form || config.costs.source == CostSourceKind::content) {
    RungParams rp{scene};
    rp.kind = config.costs.source == CostSourceKind::closed_form ? RungKind::closed_form : RungKind::content;
    rp.camera = config.camera;
    rp.coefficients = config.costs.coefficients;
    rp.limits = limits;
    rp.subsample = config.costs.subsample;
    RungCosts& r = costs.rung(rp, config);
    source = std::make_unique<RungCostSource>(r);
    poses = &r.poses();
  } else {
    CostCache::Impl::Recorded& r = costs.recorded(config.costs.trace_path);
    check_trace_matches(r.trace, config, config.costs.trace_path);
    source = std::make_unique<TraceCostSource>(cost_table(r.trace), *r.index, "trace " + config.costs.trace_path);
    poses = &r.poses;
    limits.max_depth = std::min(limits.max_depth, r.trace.header.max_depth);
  }

  // The reference each job's cost is compared with, when the scene names one.
  const CostCache::Impl::Recorded* reference = nullptr;
  std::vector<double> job_errors;
  std::chrono::steady_clock::duration reference_wall{};  // reading it: not the cost source's time
  if (!config.costs.reference_path.empty()) {
    const auto start = std::chrono::steady_clock::now();
    reference = &costs.recorded(config.costs.reference_path);
    check_trace_matches(reference->trace, config, config.costs.reference_path);
    reference_wall = std::chrono::steady_clock::now() - start;
  }

  // Effects.
  EngineParams engine_setup = engine_params(config);
  if (baseline == BaselineKind::lpt) {
    // A migrated brick is sent to its new device like an upload, without the upload's constant.
    engine_setup.brick_upload = true;
    engine_setup.upload_constant = SimTime::zero();
  }
  std::optional<FrameEngine> engine;
  std::unique_ptr<FrameReplayer> replayer;
  if (engine_setup.network_model == NetworkModel::simgrid) {
    replayer = make_frame_replayer(engine_setup, cluster.network);
  } else {
    engine.emplace(engine_setup);
  }
  const bool speeds_on = effects.device_speeds && !cluster.speeds.empty();
  FrameScheduleSetup schedule_setup = frame_schedule_setup(config, copies);
  schedule_setup.limits = limits;
  ScheduleProblem& problem = schedule_setup.problem;
  if (speeds_on) problem.speeds = cluster.speeds;
  if (effects.brick_upload) {
    // One constant for every missing brick: C plus the transfer of the largest of them (edge bricks are smaller).
    problem.upload_cost = effects.brick_upload->constant_ms + transfer_ms(unheld_bytes, cluster.network);
  }
  Rng noise = Rng::stream(config.seed, kNoiseStream);
  const bool footprints = effects.image_transfer || effects.compositing;
  result.reproducible = !(effects.scheduler_time && effects.scheduler_time->measured);

  FrameScheduler frame_scheduler(grid, std::move(schedule_setup), std::move(holders));
  std::vector<double> cost, estimate;
  std::vector<std::int32_t> upload_brick;  // upload_brick[u]: the brick of plan.uploads[u]
  FramePlan plan;
  plan.device_offset.resize(device_count + 1);
  if (options.keep_frames) result.frames.reserve(static_cast<std::size_t>(config.camera.frames));

  result.metrics.setup_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::int64_t sum_max_ns = 0, sum_min_ns = 0, sum_frame_ns = 0, sum_jobs = 0, sum_bytes = 0, sum_scheduler_ns = 0;
  std::int64_t sum_moved = 0;
  FrameBreakdown sum_parts;  // integer ns, so that the means add up as the frames do
  const std::int32_t frames = config.camera.frames;
  std::int32_t done = 0;
  const auto record = [&](std::int32_t f, const FrameOutcome& out, std::int64_t n, JobForest::UpdateStats stats,
                          double lower_bound_ms, SimTime scheduler, std::int32_t moved) {
    const auto [lo, hi] = std::minmax_element(out.busy.begin(), out.busy.end());
    sum_max_ns += hi->ns();
    sum_min_ns += lo->ns();
    sum_frame_ns += out.end.ns();
    sum_jobs += n;
    sum_bytes += out.bytes_moved;
    sum_scheduler_ns += scheduler.ns();
    sum_moved += moved;
    add_parts(sum_parts, out.breakdown);
    result.metrics.events += out.events;
    if (!options.keep_frames) return;
    FrameRecord r;
    r.frame = f;
    r.device_render_ms.reserve(device_count);
    for (const SimTime t : out.busy) r.device_render_ms.push_back(t.ms());
    r.max_render_ms = hi->ms();
    r.min_render_ms = lo->ms();
    r.frame_ms = out.end.ms();
    r.jobs = static_cast<std::int32_t>(n);
    r.splits = stats.splits;
    r.merges = stats.merges;
    r.bytes_moved = out.bytes_moved;
    r.events = out.events;
    r.lower_bound_ms = lower_bound_ms;
    r.scheduler_ms = scheduler.ms();
    r.bricks_moved = moved;
    r.parts = parts_ms(out.breakdown, 1.0);
    result.frames.push_back(std::move(r));
  };
  for (std::int32_t f = 0; f < frames; ++f) {
    const Camera camera =
        make_camera((*poses)[static_cast<std::size_t>(f)], scene.fov_y_deg, scene.image_width, scene.image_height);
    const double pixel_scale = camera.pixel_scale();  // one tan() per frame, not one per job's footprint
    source->begin_frame(FrameIndex(f), camera);
    if (engine) engine->set_trace(f == options.trace_frame ? &result.trace : nullptr);
    if (planner) {
      const auto plan_start = std::chrono::steady_clock::now();
      planner->plan(camera, pixel_scale, *source, footprints, plan);
      const auto plan_wall = std::chrono::steady_clock::now() - plan_start;
      plan.start = scheduler_delay(effects, plan_wall, planner->decisions());
      const FrameOutcome& out = replayer ? replayer->run(plan) : engine->run(plan);
      record(f, out, static_cast<std::int64_t>(plan.jobs.size()), {}, 0.0, plan.start, planner->bricks_moved());
      planner->observe(out);
      ++done;
      if (options.progress && !options.progress(done, frames)) break;
      continue;
    }
    const FrameSchedule& planned = frame_scheduler.plan(camera.forward);
    const Schedule& sched = planned.schedule;
    const std::span<const Job> jobs = frame_scheduler.jobs();
    const std::size_t n = jobs.size();

    // True costs; device d renders plan.jobs[device_offset[d] ..) in the schedule's order.
    cost.resize(n);
    if (model != nullptr && n > static_cast<std::size_t>(bricks)) model->expect_deeper_boxes();  // a split brick
    for (std::size_t j = 0; j < n; ++j) cost[j] = source->job_cost_ms(jobs[j].box);
    if (reference != nullptr) {
      for (std::size_t j = 0; j < n; ++j) {
        const std::int32_t i = reference->index->find(jobs[j].box);
        if (i < 0) {
          throw std::invalid_argument("costs.reference: " + config.costs.reference_path + " has no cost for job box " +
                                      describe(jobs[j].box) + " (set policy.max_depth to at most the trace's " +
                                      std::to_string(reference->trace.header.max_depth) + ")");
        }
        const double ref = reference->trace.cost(f, static_cast<std::size_t>(i));
        if (ref > 0) job_errors.push_back(std::abs(cost[j] - ref) / ref);
      }
    }
    plan.device_offset.assign(planned.device_offset.begin(), planned.device_offset.end());
    plan.jobs.resize(n);
    plan.uploads.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const auto j = static_cast<std::size_t>(planned.job_of[k]);
      const DeviceId d = sched.device_of_job[k];
      const double speed = speeds_on ? cluster.speeds[d.index()] : 1.0;
      FrameJob& fj = plan.jobs[static_cast<std::size_t>(planned.slot_of[k])];
      fj.render = SimTime::from_ms(cost[j] / speed);
      fj.pixels =
          footprints ? screen_footprint(camera, to_world(job_voxels(grid, jobs[j].box)), pixel_scale).pixels() : 0;
      fj.upload = -1;
      if (!frame_scheduler.held(jobs[j].box.brick)) {
        const BrickId b = jobs[j].box.brick;
        for (std::size_t u = 0; u < plan.uploads.size() && fj.upload < 0; ++u) {
          if (plan.uploads[u].device == d.value() && upload_brick[u] == b.value()) {
            fj.upload = static_cast<std::int32_t>(u);
          }
        }
        if (fj.upload < 0) {
          fj.upload = static_cast<std::int32_t>(plan.uploads.size());
          plan.uploads.push_back(FrameUpload{d.value(), grid.device_bytes(b, scene.voxel_bytes)});
          upload_brick.resize(plan.uploads.size());
          upload_brick.back() = b.value();
        }
      }
    }
    plan.start = scheduler_delay(effects, planned.schedule_wall, static_cast<std::int64_t>(n));
    const FrameOutcome& out = replayer ? replayer->run(plan) : engine->run(plan);
    record(f, out, static_cast<std::int64_t>(n), planned.stats, sched.lower_bound, plan.start, 0);

    // This frame's costs are the next frame's estimates, as measured (with noise when the scene asks for it).
    estimate.assign(cost.begin(), cost.end());
    if (effects.estimate_noise) {
      const double sigma = effects.estimate_noise->relative_sigma;
      for (double& e : estimate) e *= std::max(0.0, 1.0 + sigma * noise.normal());
    }
    frame_scheduler.set_estimates(estimate);
    ++done;
    if (options.progress && !options.progress(done, frames)) break;
  }

  RunMetrics& m = result.metrics;
  m.frames = done;
  if (done > 0) {
    const double frames_done = static_cast<double>(done);
    m.mean_max_render_ms = static_cast<double>(sum_max_ns) * 1e-6 / frames_done;
    m.mean_min_render_ms = static_cast<double>(sum_min_ns) * 1e-6 / frames_done;
    m.mean_frame_ms = static_cast<double>(sum_frame_ns) * 1e-6 / frames_done;
    m.jobs_per_frame = static_cast<double>(sum_jobs) / frames_done;
    m.bytes_moved_per_frame = static_cast<double>(sum_bytes) / frames_done;
    m.mean_scheduler_ms = static_cast<double>(sum_scheduler_ns) * 1e-6 / frames_done;
    m.bricks_moved_per_frame = static_cast<double>(sum_moved) / frames_done;
    m.frame_parts = parts_ms(sum_parts, frames_done);
  }
  if (!job_errors.empty()) {
    // The k-th smallest for k = floor(q·n) (clamped), as brickyard calibrate reports its percentiles.
    const auto nth = [&](double q) {
      const auto k =
          std::min(job_errors.size() - 1, static_cast<std::size_t>(q * static_cast<double>(job_errors.size())));
      std::nth_element(job_errors.begin(), job_errors.begin() + static_cast<std::ptrdiff_t>(k), job_errors.end());
      return job_errors[k];
    };
    m.job_errors = static_cast<std::int64_t>(job_errors.size());
    m.job_error_median = nth(0.5);
    m.job_error_p95 = nth(0.95);
  }
  m.sim_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start - reference_wall).count();
  return result;
}

std::optional<TraceMismatch> trace_mismatch(const TraceHeader& h, std::int32_t trace_frames, const SimConfig& c) {
  const auto extent = [](Extent3 e) {
    return std::to_string(e.x) + "," + std::to_string(e.y) + "," + std::to_string(e.z);
  };
  if (!(h.volume == c.scene.volume)) return TraceMismatch{"scene.volume", extent(h.volume), extent(c.scene.volume)};
  if (h.brick_size != c.scene.brick_size) {
    return TraceMismatch{"scene.brick_size", std::to_string(h.brick_size), std::to_string(c.scene.brick_size)};
  }
  if (h.image_width != c.scene.image_width || h.image_height != c.scene.image_height) {
    return TraceMismatch{"scene.image", std::to_string(h.image_width) + "x" + std::to_string(h.image_height),
                         std::to_string(c.scene.image_width) + "x" + std::to_string(c.scene.image_height)};
  }
  if (h.fov_y_deg != c.scene.fov_y_deg) {
    return TraceMismatch{"scene.fov_deg", number_text(h.fov_y_deg), number_text(c.scene.fov_y_deg)};
  }
  if (h.step != c.scene.step) return TraceMismatch{"scene.step", number_text(h.step), number_text(c.scene.step)};
  if (h.camera.seed != c.camera.seed) {
    return TraceMismatch{"camera.seed", std::to_string(h.camera.seed), std::to_string(c.camera.seed)};
  }
  if (h.camera.candidates != c.camera.candidates) {
    return TraceMismatch{"camera.candidates", std::to_string(h.camera.candidates), std::to_string(c.camera.candidates)};
  }
  if (h.camera.max_distance != c.camera.max_distance) {
    return TraceMismatch{"camera.max_distance", number_text(h.camera.max_distance), number_text(c.camera.max_distance)};
  }
  if (h.camera.max_step != c.camera.max_step) {
    return TraceMismatch{"camera.max_step", number_text(h.camera.max_step), number_text(c.camera.max_step)};
  }
  if (c.camera.frames > trace_frames) {
    return TraceMismatch{"camera.frames", "at most " + std::to_string(trace_frames), std::to_string(c.camera.frames)};
  }
  return std::nullopt;
}

}  // namespace brickyard
