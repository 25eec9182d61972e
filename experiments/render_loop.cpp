#include "experiments/render_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/camera.hpp"
#include "core/cost_model.hpp"
#include "core/job_tree.hpp"
#include "core/scheduler.hpp"
#include "gpu/cpu_raycaster.hpp"
#include "gpu/device_info.hpp"
#include "gpu/raycaster.hpp"
#include "gpu/transfer_function.hpp"
#include "sim/frame_schedule.hpp"
#include "sim/simulator.hpp"

#if BRICKYARD_HAVE_MPI
#include <mpi.h>
#endif

namespace brickyard {

namespace {

using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// FNV-1a over the 8 bytes of v.
std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) {
    h ^= (v >> (8 * i)) & 0xFF;
    h *= 1099511628211ULL;
  }
  return h;
}

static_assert(sizeof(gpu::Pixel) == 4 * sizeof(float), "a sub-image pixel travels as 4 floats");

// The sends and receives of one frame. Waiting polls with short sleeps, so that a rank that waits leaves the cores
// to the ranks that render (3 or 4 ranks on 2 cores; an MPI wait spins otherwise).
class Pending {
 public:
#if BRICKYARD_HAVE_MPI
  MPI_Request& add() { return requests_.emplace_back(MPI_REQUEST_NULL); }
  // Lets the transfers in flight move on (MPI progresses a rendezvous only inside its calls).
  void progress() {
    int done = 0;
    if (!requests_.empty())
      MPI_Testall(static_cast<int>(requests_.size()), requests_.data(), &done, MPI_STATUSES_IGNORE);
  }
  void wait() {
    if (requests_.empty()) return;  // nothing was posted (one rank: MPI is not even initialised)
    for (;;) {
      int done = 0;
      MPI_Testall(static_cast<int>(requests_.size()), requests_.data(), &done, MPI_STATUSES_IGNORE);
      if (done) break;
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
    requests_.clear();
  }

 private:
  std::vector<MPI_Request> requests_;
#else
  void progress() {}
  void wait() {}
#endif
};

#if BRICKYARD_HAVE_MPI
constexpr int kTagPing = 32767;

// Latency and bandwidth between the compositing rank and `partner`, by ping-pong: half the mean round trip of a
// 1-byte message, and of a 1 MiB one less that latency.
NetworkParams measure_network(int rank, int compositor, int partner) {
  NetworkParams n;
  if (rank != compositor && rank != partner) return n;
  const int other = rank == compositor ? partner : compositor;
  const auto round_trips = [&](std::vector<std::uint8_t>& buf, int count) {
    const auto start = Clock::now();
    for (int i = 0; i < count; ++i) {
      Pending p;
      if (rank == compositor) {
        MPI_Isend(buf.data(), static_cast<int>(buf.size()), MPI_BYTE, other, kTagPing, MPI_COMM_WORLD, &p.add());
        p.wait();
        MPI_Irecv(buf.data(), static_cast<int>(buf.size()), MPI_BYTE, other, kTagPing, MPI_COMM_WORLD, &p.add());
        p.wait();
      } else {
        MPI_Irecv(buf.data(), static_cast<int>(buf.size()), MPI_BYTE, other, kTagPing, MPI_COMM_WORLD, &p.add());
        p.wait();
        MPI_Isend(buf.data(), static_cast<int>(buf.size()), MPI_BYTE, other, kTagPing, MPI_COMM_WORLD, &p.add());
        p.wait();
      }
    }
    return ms_between(start, Clock::now()) / count / 2;  // one way, ms
  };
  std::vector<std::uint8_t> small(1), large(std::size_t{1} << 20);
  round_trips(small, 5);  // warm-up
  const double latency_ms = round_trips(small, 50);
  round_trips(large, 2);
  const double large_ms = round_trips(large, 10);
  n.latency_us = latency_ms * 1e3;
  const double transfer_ms = std::max(large_ms - latency_ms, large_ms * 0.01);
  n.bandwidth_gbps = static_cast<double>(large.size()) * 8.0 / (transfer_ms * 1e6);
  return n;
}
#endif

// What this rank renders with.
struct Renderer {
  std::unique_ptr<gpu::CpuRaycaster> cpu;
  std::unique_ptr<gpu::Raycaster> gpu;
  gpu::RenderSettings settings;

  gpu::SubImage render(const Camera& cam, const gpu::JobSpec& job) {
    if (gpu) return std::move(gpu->render_jobs(cam, std::span(&job, 1)).front());
    return cpu->render_job(cam, job, settings, gpu::Precision::single);
  }
};

std::int64_t stored_bytes(const BrickGrid& grid, std::span<const BrickId> bricks, bool on_gpu, int voxel_bytes) {
  std::int64_t bytes = 0;
  for (const BrickId b : bricks) {
    // The GPU's textures keep the voxel type; the CPU reference keeps float values.
    bytes += grid.device_bytes(b, on_gpu ? voxel_bytes : static_cast<int>(sizeof(float)));
  }
  return bytes;
}

// MemAvailable of /proc/meminfo in bytes (0 when it cannot be read: then nothing fits, and the refusal says so).
std::int64_t available_host_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::int64_t kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit) {
    if (key == "MemAvailable:") return kib * 1024;
  }
  return 0;
}

std::string mib_text(std::int64_t bytes) {
  const double m = static_cast<double>(bytes) / static_cast<double>(mib(1));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", m);
  return buf;
}

}  // namespace

std::string hash_text(std::uint64_t hash) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, hash);
  return buf;
}

std::string schedule_mismatch(std::int32_t frame, std::span<const std::uint64_t> hashes) {
  struct Group {
    std::uint64_t hash;
    std::vector<int> ranks;
  };
  std::vector<Group> groups;  // by first rank
  for (std::size_t d = 0; d < hashes.size(); ++d) {
    const auto same = std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.hash == hashes[d]; });
    if (same == groups.end()) {
      groups.push_back({hashes[d], {static_cast<int>(d)}});
    } else {
      same->ranks.push_back(static_cast<int>(d));
    }
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const Group& a, const Group& b) { return a.ranks.size() > b.ranks.size(); });
  const auto named = [](const Group& g) {
    std::string text = g.ranks.size() == 1 ? "rank " : "ranks ";
    for (std::size_t i = 0; i < g.ranks.size(); ++i) text += (i > 0 ? ", " : "") + std::to_string(g.ranks[i]);
    return text + " (hash " + hash_text(g.hash) + ")";
  };
  std::string others;
  std::size_t other_ranks = 0;
  for (std::size_t g = 1; g < groups.size(); ++g) {
    others += (g > 1 ? ", " : "") + named(groups[g]);
    other_ranks += groups[g].ranks.size();
  }
  return "frame " + std::to_string(frame) + ": " + others +
         (other_ranks == 1 ? " computed another schedule than " : " computed other schedules than ") +
         named(groups.front());
}

int compositing_rank(const SimConfig& config) {
  return config.effects.image_transfer ? config.effects.image_transfer->compositor : 0;
}

void check_renderable(const SimConfig& config_in, int ranks) {
  SimConfig config = config_in;
  config.camera.volume = config.scene.volume;
  validate_config(config);
  const EffectsParams& fx = config.effects;
  if (fx.brick_upload || fx.device_speeds || fx.estimate_noise) {
    throw std::invalid_argument(
        "effects: expected only effects the real renderer has (image_transfer, compositing, timing_broadcast, "
        "scheduler_time), got " +
        std::string(fx.brick_upload ? "brick_upload" : (fx.device_speeds ? "device_speeds" : "estimate_noise")));
  }
  if (ranks != config.cluster.devices) {
    throw std::invalid_argument("cluster.devices: expected " + std::to_string(ranks) +
                                " (one MPI rank per device), got " + std::to_string(config.cluster.devices));
  }
}

RenderResult render_distributed(const RenderSetup& setup, int rank, int ranks) {
  const auto wall_start = Clock::now();
  SimConfig config = setup.config;
  config.camera.volume = config.scene.volume;
  check_renderable(config, ranks);
  const SceneParams& scene = config.scene;
  const BrickGrid grid(scene.volume, scene.brick_size);
  const std::int32_t bricks = grid.brick_count();
  const int compositor = compositing_rank(config);
  RenderResult result;
  result.compositor = rank == compositor;

  // The distribution, as simulate() makes it.
  result.distribution = distribute(grid, distribution_params(config), &result.listing2);
  const std::vector<std::vector<DeviceId>> holders = holders_of(result.distribution, bricks);
  for (std::int32_t b = 0; b < bricks; ++b) {
    if (holders[static_cast<std::size_t>(b)].empty()) {
      throw std::invalid_argument(
          "cluster.memory_mib: brick " + std::to_string(b) +
          " is held by no device (the real renderer uploads none); give the devices more memory");
    }
  }
  const int copies = max_copies(result.distribution, bricks);
  const std::vector<BrickId>& mine = result.distribution.bricks_of[static_cast<std::size_t>(rank)];

  // The device: this rank's GPU (one per rank on its node), else the CPU reference raycaster.
  int local_rank = rank, local_ranks = 1;
#if BRICKYARD_HAVE_MPI
  if (ranks > 1) {
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node);
    MPI_Comm_rank(node, &local_rank);
    MPI_Comm_size(node, &local_ranks);
    MPI_Comm_free(&node);
  }
#endif
  gpu::DeviceInfo dev;
  if (setup.options.backend != RenderBackend::cpu) {
    dev = gpu::select_device(local_rank);
    if (setup.options.backend == RenderBackend::gpu && !dev.available) {
      throw std::invalid_argument("render.backend: expected a GPU on rank " + std::to_string(rank) + ", got none (" +
                                  dev.why_unavailable + ")");
    }
  }
  const bool on_gpu = dev.available;

  // Memory: every rank's bricks as its renderer stores them against what it has, known to every rank before
  // anything is generated or read, so that all refuse alike.
  std::int64_t need = stored_bytes(grid, mine, on_gpu, scene.voxel_bytes);
  std::int64_t room = setup.options.memory_mib > 0 ? mib(setup.options.memory_mib)
                                                   : (on_gpu ? dev.free_bytes : available_host_bytes() / local_ranks);
  std::vector<std::int64_t> needs(static_cast<std::size_t>(ranks), need), rooms(static_cast<std::size_t>(ranks), room);
#if BRICKYARD_HAVE_MPI
  if (ranks > 1) {
    MPI_Allgather(&need, 1, MPI_INT64_T, needs.data(), 1, MPI_INT64_T, MPI_COMM_WORLD);
    MPI_Allgather(&room, 1, MPI_INT64_T, rooms.data(), 1, MPI_INT64_T, MPI_COMM_WORLD);
  }
#endif
  for (int d = 0; d < ranks; ++d) {
    const auto i = static_cast<std::size_t>(d);
    if (needs[i] <= rooms[i]) continue;
    result.refused = MemoryRefusal{
        "/render/memory_mib: expected room for the " + std::to_string(result.distribution.bricks_of[i].size()) +
        " bricks of rank " + std::to_string(d) + " (" + mib_text(needs[i]) +
        " MiB as its renderer stores them, ghost voxels included; the CPU reference keeps float voxels), got " +
        mib_text(rooms[i]) + " MiB" +
        (setup.options.memory_mib > 0 ? ""
                                      : " (what the rank has: GPU free memory, or host memory over its node's ranks)")};
    return result;
  }

  Renderer renderer;
  renderer.settings.step = scene.step;
  renderer.settings.ert_opacity = setup.options.ert;
  renderer.settings.tf = gpu::make_transfer_function(setup.options.tf, scene.step);
  // The bricks: read from the volume file, each alone (only this rank's voxels), or generated.
  const gpu::VoxelType type = scene_voxel_type(scene);
  std::optional<gpu::VolumeFile> file;
  if (!setup.options.volume_file.empty()) file = open_render_volume(setup.options, scene);
  if (on_gpu) {
    renderer.gpu = file ? std::make_unique<gpu::Raycaster>(grid, *file, mine)
                        : std::make_unique<gpu::Raycaster>(grid, setup.options.volume, type, mine);
    renderer.gpu->set_settings(renderer.settings);
    renderer.gpu->set_unroll(gpu::kFastestUnroll);
    renderer.gpu->set_ray_order(gpu::parse_ray_order(gpu::kFastestRayOrder));
    result.backend =
        "gpu: " + dev.name + " (GPU " + std::to_string(dev.ordinal) + " of " + std::to_string(dev.count) + ")";
  } else {
    renderer.cpu = file ? std::make_unique<gpu::CpuRaycaster>(grid, *file, mine)
                        : std::make_unique<gpu::CpuRaycaster>(grid, setup.options.volume, type, mine);
    renderer.cpu->set_threads(setup.options.threads);
    result.backend = "cpu";
  }

  MeasuredEffects& effects = result.effects;
  effects.compositor = compositor;
  effects.network_effects = ranks > 1;
#if BRICKYARD_HAVE_MPI
  if (ranks > 1) {
    effects.network = measure_network(rank, compositor, (compositor + 1) % ranks);
    MPI_Barrier(MPI_COMM_WORLD);
  }
#endif

  const std::vector<CameraPose> poses = camera_path(config.camera);
  const std::int32_t frames = config.camera.frames;
  FrameScheduler frame_scheduler(grid, frame_schedule_setup(config, copies), holders);
  std::vector<std::int32_t> counts(static_cast<std::size_t>(ranks)), displs(static_cast<std::size_t>(ranks));
  std::vector<float> my_ms, all_ms, cost;
  std::vector<double> estimate;
  std::vector<gpu::SubImage> subs;
  std::vector<VoxelBox> boxes;
  std::vector<float> spans;  // this rank's render span per frame
  double composite_ms_total = 0;
  std::int64_t layer_pixels_total = 0;

  for (std::int32_t f = 0; f < frames; ++f) {
    if (setup.fault && setup.fault->rank == rank && setup.fault->frame == f) {
      if (setup.fault->kind == RenderFault::Kind::kill) std::raise(SIGKILL);
      if (setup.fault->kind == RenderFault::Kind::error) {
        throw std::runtime_error("frame " + std::to_string(f) + ": injected fault (--inject-fault)");
      }
      // Other estimates than every other rank plans from: the last job above all others together, so that it comes
      // first and Eq. 2's threshold changes.
      estimate.clear();
      double total = 0;
      for (const Job& j : frame_scheduler.jobs()) {
        estimate.push_back(j.estimate);
        total += j.estimate;
      }
      estimate.back() += total + 1.0;
      frame_scheduler.set_estimates(estimate);
    }
    const auto t0 = Clock::now();
    const Camera camera =
        make_camera(poses[static_cast<std::size_t>(f)], scene.fov_y_deg, scene.image_width, scene.image_height);
    const FrameSchedule& planned = frame_scheduler.plan(camera.forward);
    const Schedule& sched = planned.schedule;
    const std::span<const Job> jobs = frame_scheduler.jobs();
    const std::size_t n = jobs.size();
    if (n > 32766) throw std::invalid_argument("frame " + std::to_string(f) + ": more than 32766 jobs");
    for (int d = 0; d < ranks; ++d) {
      const auto i = static_cast<std::size_t>(d);
      displs[i] = planned.device_offset[i];
      counts[i] = planned.device_offset[i + 1] - planned.device_offset[i];
    }
    std::uint64_t hash = mix(14695981039346656037ULL, static_cast<std::uint64_t>(f));
    for (std::size_t k = 0; k < n; ++k) {
      const JobBox& b = jobs[static_cast<std::size_t>(planned.job_of[k])].box;
      hash = mix(hash, static_cast<std::uint64_t>(b.brick.value()) | (std::uint64_t{b.level[0]} << 32) |
                           (std::uint64_t{b.level[1]} << 40) | (std::uint64_t{b.level[2]} << 48));
      hash = mix(hash, b.index[0] | (std::uint64_t{b.index[1]} << 21) | (std::uint64_t{b.index[2]} << 42));
      hash = mix(hash, static_cast<std::uint64_t>(sched.device_of_job[k].value()));
    }
#if BRICKYARD_HAVE_MPI
    if (ranks > 1) {
      // Also the frame's start in step: every rank has scheduled before any renders.
      std::vector<std::uint64_t> hashes(static_cast<std::size_t>(ranks));
      Pending p;
      MPI_Iallgather(&hash, 1, MPI_UINT64_T, hashes.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD, &p.add());
      p.wait();
      if (std::any_of(hashes.begin(), hashes.end(), [&](std::uint64_t h) { return h != hash; })) {
        throw std::runtime_error(schedule_mismatch(f, hashes));
      }
    }
#endif
    const auto t_scheduled = Clock::now();

    // The sub-images: the compositing rank receives every other rank's into place while it renders its own.
    const auto job_spec = [&](std::size_t k) {
      const JobBox& b = jobs[static_cast<std::size_t>(planned.job_of[k])].box;
      return gpu::JobSpec{b.brick, job_voxels(grid, b)};
    };
    const bool composites = rank == compositor;
    Pending transfers;
    subs.assign(composites ? n : 0, gpu::SubImage{});
    std::int64_t layer_pixels = 0;
    if (composites) {
      boxes.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        const gpu::JobSpec spec = job_spec(k);
        boxes[k] = spec.box;
        subs[k].rect = screen_footprint(camera, to_world(spec.box));
        layer_pixels += subs[k].rect.pixels();
#if BRICKYARD_HAVE_MPI
        const int from = sched.device_of_job[k].value();
        if (from == rank) continue;
        subs[k].pixels.resize(static_cast<std::size_t>(subs[k].rect.pixels()));
        MPI_Irecv(subs[k].pixels.data(), static_cast<int>(4 * subs[k].pixels.size()), MPI_FLOAT, from,
                  static_cast<int>(k), MPI_COMM_WORLD, &transfers.add());
#endif
      }
    }
    std::vector<gpu::SubImage> sent;  // kept until their sends are done
    const auto first = static_cast<std::size_t>(displs[static_cast<std::size_t>(rank)]);
    const auto mine_n = static_cast<std::size_t>(counts[static_cast<std::size_t>(rank)]);
    sent.reserve(composites ? 0 : mine_n);
    my_ms.resize(mine_n);
    for (std::size_t i = 0; i < mine_n; ++i) {
      const auto k = static_cast<std::size_t>(planned.by_device[first + i]);
      const gpu::JobSpec spec = job_spec(k);
      const auto start = Clock::now();
      gpu::SubImage sub = renderer.render(camera, spec);
      my_ms[i] = static_cast<float>(ms_between(start, Clock::now()));
      if (composites) {
        subs[k] = std::move(sub);
      } else {
#if BRICKYARD_HAVE_MPI
        sent.push_back(std::move(sub));
        MPI_Isend(sent.back().pixels.data(), static_cast<int>(4 * sent.back().pixels.size()), MPI_FLOAT, compositor,
                  static_cast<int>(k), MPI_COMM_WORLD, &transfers.add());
#endif
      }
      transfers.progress();
    }
    // Every rank's times, one float per job, posted as soon as this rank has rendered.
    all_ms.resize(n);
    Pending times;
#if BRICKYARD_HAVE_MPI
    if (ranks > 1) {
      MPI_Iallgatherv(my_ms.data(), static_cast<int>(mine_n), MPI_FLOAT, all_ms.data(), counts.data(), displs.data(),
                      MPI_FLOAT, MPI_COMM_WORLD, &times.add());
    } else {
      std::copy(my_ms.begin(), my_ms.end(), all_ms.begin());
    }
#else
    std::copy(my_ms.begin(), my_ms.end(), all_ms.begin());
#endif
    const auto t_rendered = Clock::now();
    spans.push_back(static_cast<float>(ms_between(t_scheduled, t_rendered)));
    transfers.wait();
    const auto t_received = Clock::now();
    gpu::Image image;
    double composite_ms = 0;
    if (composites) {
      const auto tc = Clock::now();
      image = gpu::composite(scene.image_width, scene.image_height, subs, gpu::visibility_order(boxes, camera.eye));
      composite_ms = ms_between(tc, Clock::now());
    }
    const auto t_composited = Clock::now();
    times.wait();
    const auto t_end = Clock::now();

    // The times are the next frame's estimates, in leaf order; the frame's records.
    cost.assign(n, 0.0f);
    RenderFrameResult r;
    r.frame = f;
    r.device_render_ms.assign(static_cast<std::size_t>(ranks), 0.0);
    for (std::size_t p = 0, d = 0; p < n; ++p) {
      while (static_cast<std::int32_t>(p) >= displs[d] + counts[d]) ++d;
      const auto k = static_cast<std::size_t>(planned.by_device[p]);
      cost[static_cast<std::size_t>(planned.job_of[k])] = all_ms[p];
      r.device_render_ms[d] += static_cast<double>(all_ms[p]);
    }
    estimate.assign(cost.begin(), cost.end());
    if (composites) {
      MeasuredFrame m;
      m.boxes.reserve(n);
      for (const Job& j : jobs) m.boxes.push_back(j.box);
      m.ms = cost;
      result.measured.push_back(std::move(m));
      const auto [lo, hi] = std::minmax_element(r.device_render_ms.begin(), r.device_render_ms.end());
      r.max_render_ms = *hi;
      r.min_render_ms = *lo;
      r.frame_ms = ms_between(t0, t_end);
      r.schedule_ms = ms_between(t0, t_scheduled);
      r.composite_ms = composite_ms;
      r.receive_wait_ms = ms_between(t_rendered, t_received);
      r.times_wait_ms = ms_between(t_composited, t_end);
      r.layer_pixels = layer_pixels;
      r.jobs = static_cast<std::int32_t>(n);
      r.splits = planned.stats.splits;
      r.merges = planned.stats.merges;
      r.schedule_hash = hash;
      composite_ms_total += composite_ms;
      layer_pixels_total += layer_pixels;
      result.frames.push_back(r);
      if (setup.on_frame) setup.on_frame(result.frames.back(), image);
    }
    frame_scheduler.set_estimates(estimate);
  }
  // Every rank's spans, gathered once at the end (they decide nothing during the run).
  std::vector<float> all_spans(rank == compositor ? spans.size() * static_cast<std::size_t>(ranks) : 0);
#if BRICKYARD_HAVE_MPI
  if (ranks > 1) {
    MPI_Gather(spans.data(), static_cast<int>(spans.size()), MPI_FLOAT, all_spans.data(),
               static_cast<int>(spans.size()), MPI_FLOAT, compositor, MPI_COMM_WORLD);
  } else {
    all_spans = spans;
  }
#else
  all_spans = spans;
#endif
  for (std::size_t f = 0; f < result.frames.size(); ++f) {
    for (int d = 0; d < ranks; ++d) {
      result.frames[f].device_span_ms.push_back(all_spans[static_cast<std::size_t>(d) * spans.size() + f]);
    }
  }
  if (layer_pixels_total > 0)
    effects.ns_per_pixel_layer = composite_ms_total * 1e6 / static_cast<double>(layer_pixels_total);
  result.wall_s = ms_between(wall_start, Clock::now()) * 1e-3;
  return result;
}

}  // namespace brickyard
