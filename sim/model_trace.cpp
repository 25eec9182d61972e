#include "sim/model_trace.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include "core/cost_model.hpp"
#include "sim/trace_cost_source.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace brickyard {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
constexpr std::size_t kHugePage = std::size_t{2} << 20;

// Room for n costs, not zero-filled (every frame is written before it is read), in 2 MiB pages where Linux offers
// them: the Table 1 trace is about 100 MB, and faulting it in 4 KiB pages took 40% of building it (on the 2-core VM).
CostStorage allocate_costs(std::size_t n) {
  const std::size_t bytes = std::max<std::size_t>(1, (n * sizeof(float) + kHugePage - 1) / kHugePage) * kHugePage;
  void* memory = std::aligned_alloc(kHugePage, bytes);
  if (memory == nullptr) throw std::bad_alloc();
#if defined(__linux__)
  madvise(memory, bytes, MADV_HUGEPAGE);  // a hint: without it the pages are only smaller
#endif
  return CostStorage(static_cast<float*>(memory));
}

// Blocks of s pixels along an image axis of n pixels, as trace_box takes them: block i covers [s·i, min(s·i+s, n))
// and is represented by the ray through its centre.
struct Blocks {
  int s, n;
  [[nodiscard]] int count() const { return (n + s - 1) / s; }
  [[nodiscard]] double centre(int i) const { return 0.5 * static_cast<double>(s * i + std::min(s * i + s, n)); }
  [[nodiscard]] std::int64_t pixels(int i) const { return std::min(s * i + s, n) - s * i; }
};

}  // namespace

bool same_model(const ModelTraceParams& a, const ModelTraceParams& b) {
  const auto camera = [](const CameraPathParams& c) {
    return std::tuple(c.volume.x, c.volume.y, c.volume.z, c.frames, c.seed, c.candidates, c.max_distance, c.max_step);
  };
  const auto coeff = [](const CostCoefficients& c) { return std::tuple(c.alpha, c.beta, c.gamma); };
  return static_cast<const SceneParams&>(a) == static_cast<const SceneParams&>(b) &&
         camera(a.camera) == camera(b.camera) && coeff(a.coefficients) == coeff(b.coefficients) &&
         a.subsample == b.subsample && a.limits.max_depth == b.limits.max_depth &&
         a.limits.min_edge == b.limits.min_edge;
}

namespace {

// The checks every model builder makes, before any thread starts; returns the camera path.
std::vector<CameraPose> checked_poses(const ModelTraceParams& params) {
  if (!(params.camera.volume == params.volume)) {
    throw std::invalid_argument("camera.volume: expected the scene's volume");
  }
  if (params.subsample < 1) {
    throw std::invalid_argument("costs.subsample: expected >= 1, got " + std::to_string(params.subsample));
  }
  if (!(params.step >= kMinRayStep && params.step <= kMaxRayStep)) {
    throw std::invalid_argument("scene.step: expected voxels in " + ray_step_range() + ", got " +
                                number_text(params.step));
  }
  (void)BrickGrid(params.volume, params.brick_size);
  std::vector<CameraPose> poses = camera_path(params.camera);
  // Validates fov and image size once, with core's message.
  (void)make_camera(poses.front(), params.fov_y_deg, params.image_width, params.image_height);
  return poses;
}

// The grid of the planes `cuts` (per axis ascending and distinct, at least two).
ModelCellGrid cell_grid(const std::array<std::vector<std::int64_t>, 3>& cuts) {
  ModelCellGrid g;
  for (std::size_t a = 0; a < 3; ++a) {
    const std::vector<std::int64_t>& c = cuts[a];
    g.planes[a].push_back(-infinity);
    for (const std::int64_t v : c) g.planes[a].push_back(static_cast<double>(v));
    g.planes[a].push_back(infinity);
    for (std::int32_t i = 0; i + 1 < static_cast<std::int32_t>(c.size()); ++i) {
      for (std::int64_t v = c[static_cast<std::size_t>(i)]; v < c[static_cast<std::size_t>(i) + 1]; ++v) {
        g.cell_of[a].push_back(i);
      }
    }
    g.cells[a] = static_cast<std::int32_t>(c.size()) - 1;
  }
  return g;
}

// Where a walk adds its counts: cell index = x + stride[1]·y + stride[2]·z.
struct WalkCounts {
  std::array<std::int64_t, 3> stride{};
  std::int64_t* samples{nullptr};
  std::int64_t* entries{nullptr};
  std::array<std::int64_t*, 3> crossings{};  // only read when the walk counts crossings
};

// ceil for x >= 0, as two conversions: std::ceil is a library call on baseline x86-64.
inline double ceil_nonnegative(double x) {
  const auto f = static_cast<double>(static_cast<std::int64_t>(x));
  return f < x ? f + 1.0 : f;
}

// One ray through the grid (3D DDA): per cell it passes, its lattice samples and one entry, and (kCrossings) one
// crossing of the face it came through. The whole-brick walk needs no crossings: there every step enters another
// brick.
template <bool kCrossings>
void walk_ray(const ModelCellGrid& g, Vec3 eye, Vec3 dir, std::int64_t weight, double step_length,
              const WalkCounts& s) {
  // The slab test of core/cost_model.cpp, term for term: t = (plane - eye) · (1 / dir), so that every t below is
  // the very number trace_box computes for the same plane.
  std::array<double, 3> inv{};
  std::array<bool, 3> parallel{};
  double enter = 0.0, exit = infinity;
  for (int a = 0; a < 3; ++a) {
    const std::size_t u = static_cast<std::size_t>(a);
    inv[u] = 1.0 / dir[a];
    parallel[u] = !std::isfinite(inv[u]);
    const double lo = g.planes[u][1];
    const double hi = g.planes[u][static_cast<std::size_t>(g.cells[u]) + 1];
    if (parallel[u]) {
      if (!(lo <= eye[a] && eye[a] < hi)) return;
      continue;
    }
    const double t0 = (lo - eye[a]) * inv[u];
    const double t1 = (hi - eye[a]) * inv[u];
    enter = std::max(enter, std::min(t0, t1));
    exit = std::min(exit, std::max(t0, t1));
  }
  if (!(enter < exit)) return;

  // The cell the ray is in just after `enter` (planes crossed at exactly `enter` count as crossed), and per axis
  // the next plane it crosses. plane[a] points into g.planes[a]; real plane i is g.planes[a][i + 1].
  std::array<const double*, 3> plane{};
  std::array<std::int64_t, 3> step{};
  std::array<double, 3> next{};
  std::int64_t index = 0;
  for (int a = 0; a < 3; ++a) {
    const std::size_t u = static_cast<std::size_t>(a);
    const double* p = g.planes[u].data() + 1;
    const std::int32_t n = g.cells[u];
    const auto t_of = [&](std::int32_t i) { return (p[i] - eye[a]) * inv[u]; };
    std::int32_t c = 0;
    if (parallel[u]) {
      c = static_cast<std::int32_t>(std::upper_bound(p, p + n + 1, eye[a]) - p) - 1;
      plane[u] = g.planes[u].data();  // never followed: this axis's next crossing is at +inf
      next[u] = infinity;
    } else {
      // A first guess from the entry point's voxel, corrected by comparing the t of the planes around it.
      const double pos = eye[a] + dir[a] * enter;
      const auto& guess = g.cell_of[u];
      const double clamped = std::clamp(pos, 0.0, static_cast<double>(guess.size() - 1));
      c = guess[static_cast<std::size_t>(clamped)];
      if (dir[a] > 0) {
        while (c + 1 < n && t_of(c + 1) <= enter) ++c;
        while (c > 0 && t_of(c) > enter) --c;
        plane[u] = p + c + 1;
        step[u] = s.stride[u];
      } else {
        while (c > 0 && t_of(c) <= enter) --c;
        while (c + 1 < n && t_of(c + 1) > enter) ++c;
        plane[u] = p + c;
        step[u] = -s.stride[u];
      }
      next[u] = (*plane[u] - eye[a]) * inv[u];
    }
    index += c * s.stride[u];
  }
  const std::ptrdiff_t back[3] = {step[0] > 0 ? 1 : -1, step[1] > 0 ? 1 : -1, step[2] > 0 ? 1 : -1};

  const double inv_step = 1.0 / step_length;
  std::int64_t* samples = s.samples;
  std::int64_t* entries = s.entries;
  entries[index] += weight;
  double k_prev = ceil_nonnegative(enter * inv_step);
  double n0 = next[0], n1 = next[1], n2 = next[2];
  for (;;) {
    // The axis whose plane comes first; ties to the lowest axis (a zero-length cell in between).
    int a;
    double t;
    if (n0 <= n1 && n0 <= n2) {
      a = 0;
      t = n0;
    } else if (n1 <= n2) {
      a = 1;
      t = n1;
    } else {
      a = 2;
      t = n2;
    }
    if (t >= exit) {
      samples[index] += weight * static_cast<std::int64_t>(ceil_nonnegative(exit * inv_step) - k_prev);
      return;
    }
    const double k = ceil_nonnegative(t * inv_step);
    samples[index] += weight * static_cast<std::int64_t>(k - k_prev);
    k_prev = k;
    const std::size_t u = static_cast<std::size_t>(a);
    const std::int64_t from = index;
    index += step[u];
    if constexpr (kCrossings) {
      s.crossings[u][std::max(from, index)] += weight;  // the face is the higher cell's low face
    }
    entries[index] += weight;
    plane[u] += back[u];
    const double t_next = (*plane[u] - eye[a]) * inv[u];
    if (a == 0) {
      n0 = t_next;
    } else if (a == 1) {
      n1 = t_next;
    } else {
      n2 = t_next;
    }
  }
}

// Every ray of the frame, as trace_box takes them: one per block of s × s pixels, through the block's centre,
// weighted by the block's pixels.
template <bool kCrossings>
void walk_frame(const ModelCellGrid& g, const Camera& cam, int subsample, double step, const WalkCounts& counts) {
  const Blocks bx{subsample, cam.width};
  const Blocks by{subsample, cam.height};
  const double scale = cam.pixel_scale();
  for (int j = 0; j < by.count(); ++j) {
    for (int i = 0; i < bx.count(); ++i) {
      walk_ray<kCrossings>(g, cam.eye, normalize(cam.image_dir(bx.centre(i), by.centre(j), scale)),
                           bx.pixels(i) * by.pixels(j), step, counts);
    }
  }
}

float model_cost(const CostCoefficients& k, std::int64_t rays, std::int64_t samples) {
  return static_cast<float>(job_cost(k, RayStats{static_cast<double>(rays), static_cast<double>(samples)}));
}

}  // namespace

ModelBoxTracer::ModelBoxTracer(const ModelTraceParams& params) : params_(params), poses_(checked_poses(params)) {
  const BrickGrid grid(params.volume, params.brick_size);
  TraceHeader& h = shape_.header;
  h.gpu = "none: analytic cost model";
  h.volume_source = "analytic cost model (alpha " + std::to_string(params.coefficients.alpha) + " ms/sample, beta " +
                    std::to_string(params.coefficients.beta) + " ms/ray, gamma " +
                    std::to_string(params.coefficients.gamma) + " ms/job, subsample " +
                    std::to_string(params.subsample) + ")";
  set_scene(h, params);
  h.camera = params.camera;
  h.max_depth = params.limits.max_depth;
  h.limits = params.limits;

  shape_.brick_offset.push_back(0);
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    for (const JobBox& box : reachable_boxes(grid, BrickId(b), params.limits.max_depth, params.limits))
      shape_.boxes.push_back(box);
    shape_.brick_offset.push_back(static_cast<std::int32_t>(shape_.boxes.size()));
  }
  shape_.frames = static_cast<std::int32_t>(poses_.size());

  std::vector<VoxelBox> voxels;
  voxels.reserve(shape_.boxes.size());
  for (const JobBox& box : shape_.boxes) voxels.push_back(job_voxels(grid, box));
  std::array<std::vector<std::int64_t>, 3> cuts;
  for (std::size_t a = 0; a < 3; ++a) {
    for (const VoxelBox& v : voxels) {
      cuts[a].push_back(v.lo[a]);
      cuts[a].push_back(v.hi[a]);
    }
    std::sort(cuts[a].begin(), cuts[a].end());
    cuts[a].erase(std::unique(cuts[a].begin(), cuts[a].end()), cuts[a].end());
  }
  grid_ = cell_grid(cuts);
  plans_.resize(voxels.size());
  for (std::size_t a = 0; a < 3; ++a) {
    const auto index_of = [&](std::int64_t v) {
      return static_cast<std::int32_t>(std::lower_bound(cuts[a].begin(), cuts[a].end(), v) - cuts[a].begin());
    };
    for (std::size_t i = 0; i < voxels.size(); ++i) {
      plans_[i].lo[a] = index_of(voxels[i].lo[a]);
      plans_[i].hi[a] = index_of(voxels[i].hi[a]);
    }
  }
  const BoxIndex index(shape_);
  for (std::size_t i = 0; i < plans_.size(); ++i) {
    for (int a = 0; a < 3 && plans_[i].half0 < 0; ++a) {
      const std::array<JobBox, 2> halves = split_job(shape_.boxes[i], a);
      const std::int32_t h0 = index.find(halves[0]), h1 = index.find(halves[1]);
      if (h0 < 0 || h1 < 0) continue;
      plans_[i].half0 = h0;
      plans_[i].half1 = h1;
      plans_[i].axis = a;
      plans_[i].mid = plans_[static_cast<std::size_t>(h1)].lo[static_cast<std::size_t>(a)];
    }
  }
}

ModelBoxTracer::Scratch::Scratch(const ModelBoxTracer& tracer) {
  const std::array<std::int32_t, 3>& n = tracer.grid_.cells;
  stride = {1, n[0], static_cast<std::int64_t>(n[0]) * n[1]};
  const auto cells = static_cast<std::size_t>(stride[2] * n[2]);
  samples.resize(cells);
  entries.resize(cells);
  for (auto& c : crossings) c.resize(cells);
  prefix.resize(5 * static_cast<std::size_t>(n[0] + 1) * static_cast<std::size_t>(n[1] + 1) *
                static_cast<std::size_t>(n[2] + 1));
  box_samples.resize(tracer.plans_.size());
  box_rays.resize(tracer.plans_.size());
}

void ModelBoxTracer::compute_frame(std::int32_t frame, Scratch& s, float* out) const {
  const Camera cam = make_camera(poses_[static_cast<std::size_t>(frame)], params_.fov_y_deg, params_.image_width,
                                 params_.image_height);
  std::fill(s.samples.begin(), s.samples.end(), 0);
  std::fill(s.entries.begin(), s.entries.end(), 0);
  for (auto& c : s.crossings) std::fill(c.begin(), c.end(), 0);
  walk_frame<true>(grid_, cam, params_.subsample, params_.step,
                   WalkCounts{s.stride,
                              s.samples.data(),
                              s.entries.data(),
                              {s.crossings[0].data(), s.crossings[1].data(), s.crossings[2].data()}});

  // Inclusive 3D prefix sums, one grid per counter: P[x][y][z] = sum over cells < (x, y, z).
  const std::array<std::int32_t, 3>& cells = grid_.cells;
  const std::int64_t px = 1, py = cells[0] + 1, pz = py * (cells[1] + 1);
  const auto grid_size = static_cast<std::size_t>(pz * (cells[2] + 1));
  const std::array<const std::vector<std::int64_t>*, 5> sources{&s.samples, &s.entries, &s.crossings[0],
                                                                &s.crossings[1], &s.crossings[2]};
  for (std::size_t g = 0; g < 5; ++g) {
    std::int64_t* p = s.prefix.data() + g * grid_size;
    const std::vector<std::int64_t>& src = *sources[g];
    std::fill(p, p + grid_size, 0);
    for (std::int32_t z = 0; z < cells[2]; ++z) {
      for (std::int32_t y = 0; y < cells[1]; ++y) {
        std::int64_t row = 0;
        for (std::int32_t x = 0; x < cells[0]; ++x) {
          row += src[static_cast<std::size_t>(x + s.stride[1] * y + s.stride[2] * z)];
          const std::int64_t at = (x + 1) * px + (y + 1) * py + (z + 1) * pz;
          p[at] = row + p[at - py] + p[at - pz] - p[at - py - pz];
        }
      }
    }
  }
  const auto box_sum = [&](std::size_t g, std::array<std::int32_t, 3> lo, std::array<std::int32_t, 3> hi) {
    const std::int64_t* p = s.prefix.data() + g * grid_size;
    const auto at = [&](std::int32_t x, std::int32_t y, std::int32_t z) { return p[x * px + y * py + z * pz]; };
    return at(hi[0], hi[1], hi[2]) - at(lo[0], hi[1], hi[2]) - at(hi[0], lo[1], hi[2]) - at(hi[0], hi[1], lo[2]) +
           at(lo[0], lo[1], hi[2]) + at(lo[0], hi[1], lo[2]) + at(hi[0], lo[1], lo[2]) - at(lo[0], lo[1], lo[2]);
  };

  // Halves come after their box in the trace (one level deeper), so going backwards they are always done first.
  for (std::size_t b = plans_.size(); b-- > 0;) {
    const BoxPlan& r = plans_[b];
    std::int64_t samples = 0, rays = 0;
    if (r.half0 >= 0) {
      const auto h0 = static_cast<std::size_t>(r.half0), h1 = static_cast<std::size_t>(r.half1);
      std::array<std::int32_t, 3> lo = r.lo, hi = r.hi;
      lo[static_cast<std::size_t>(r.axis)] = r.mid;
      hi[static_cast<std::size_t>(r.axis)] = r.mid + 1;
      samples = s.box_samples[h0] + s.box_samples[h1];
      rays = s.box_rays[h0] + s.box_rays[h1] - box_sum(static_cast<std::size_t>(2 + r.axis), lo, hi);
    } else {
      samples = box_sum(0, r.lo, r.hi);
      rays = box_sum(1, r.lo, r.hi);
      for (std::size_t a = 0; a < 3; ++a) {
        if (r.hi[a] - r.lo[a] < 2) continue;  // no face between two of the box's cells on this axis
        std::array<std::int32_t, 3> lo = r.lo;
        lo[a] += 1;
        rays -= box_sum(2 + a, lo, r.hi);
      }
    }
    s.box_samples[b] = samples;
    s.box_rays[b] = rays;
    out[b] = model_cost(params_.coefficients, rays, samples);
  }
}

ModelTraceBuilder::ModelTraceBuilder(const ModelTraceParams& params)
    : tracer_(params), costs_(allocate_costs(tracer_.shape().boxes.size() * tracer_.poses().size())) {}

void ModelTraceBuilder::compute_frames(std::int32_t begin, std::int32_t end) {
  ModelBoxTracer::Scratch s(tracer_);
  const std::size_t boxes = shape().boxes.size();
  for (std::int32_t f = begin; f < end; ++f)
    tracer_.compute_frame(f, s, costs_.get() + static_cast<std::size_t>(f) * boxes);
}

Trace ModelTraceBuilder::trace() const {
  Trace t = shape();
  const CostTable c = costs();
  t.cost_ms.assign(c.costs, c.costs + static_cast<std::size_t>(c.frames) * c.boxes);
  return t;
}

Trace model_trace(const ModelTraceParams& params) {
  ModelTraceBuilder builder(params);
  builder.compute_frames(0, builder.frames());
  return builder.trace();
}

FrameTables::FrameTables(std::size_t frames, std::size_t size, bool contiguous)
    : size_(size),
      block_(contiguous ? allocate_costs(frames * size) : nullptr),
      published_(std::make_unique<std::atomic<const float*>[]>(frames)),
      owned_(contiguous ? 0 : frames),
      state_(frames, 0) {}

std::int32_t FrameTables::computed() const {
  const std::lock_guard lock(mutex_);
  return static_cast<std::int32_t>(std::count(state_.begin(), state_.end(), 2));
}

ModelCosts::ModelCosts(const ModelTraceParams& params, std::size_t eager_bytes)
    : params_(params),
      poses_(checked_poses(params)),
      bricks_(BrickGrid(params.volume, params.brick_size).brick_count()),
      brick_tables_(poses_.size(), static_cast<std::size_t>(bricks_), true) {
  const BrickGrid grid(params.volume, params.brick_size);
  const std::size_t boxes_estimate = reachable_boxes(grid, BrickId(0), params.limits.max_depth, params.limits).size() *
                                     static_cast<std::size_t>(bricks_);
  eager_ = boxes_estimate * (poses_.size() * sizeof(float) + kTracerBytesPerBox) <= eager_bytes;
  std::array<std::vector<std::int64_t>, 3> cuts;
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::int64_t v = 0; v < params.volume[static_cast<int>(a)]; v += params.brick_size) cuts[a].push_back(v);
    cuts[a].push_back(params.volume[static_cast<int>(a)]);
  }
  brick_grid_ = cell_grid(cuts);
}

void ModelCosts::compute_box_frames(std::int32_t begin, std::int32_t end) {
  ModelBoxTracer::Scratch scratch(boxes());
  for (std::int32_t f = begin; f < end; ++f) (void)box_costs(f, scratch);
}

const float* ModelCosts::brick_costs(std::int32_t frame) {
  return brick_tables_.get(static_cast<std::size_t>(frame), [&](float* out) {
    const auto n = static_cast<std::size_t>(bricks_);
    std::vector<std::int64_t> samples(n), entries(n);
    const std::array<std::int32_t, 3>& cells = brick_grid_.cells;
    const Camera cam = make_camera(poses_[static_cast<std::size_t>(frame)], params_.fov_y_deg, params_.image_width,
                                   params_.image_height);
    walk_frame<false>(
        brick_grid_, cam, params_.subsample, params_.step,
        WalkCounts{{1, cells[0], static_cast<std::int64_t>(cells[0]) * cells[1]}, samples.data(), entries.data(), {}});
    for (std::size_t b = 0; b < n; ++b) out[b] = model_cost(params_.coefficients, entries[b], samples[b]);
  });
}

void ModelCosts::build_boxes() {
  std::call_once(boxes_once_, [this] {
    tracer_ = std::make_unique<ModelBoxTracer>(params_);
    index_ = std::make_unique<BoxIndex>(tracer_->shape());
    box_tables_ = std::make_unique<FrameTables>(poses_.size(), tracer_->shape().boxes.size(), eager_);
    boxes_built_.store(true, std::memory_order_release);
  });
}

const ModelBoxTracer& ModelCosts::boxes() {
  build_boxes();
  return *tracer_;
}

const BoxIndex& ModelCosts::box_index() {
  build_boxes();
  return *index_;
}

const float* ModelCosts::box_costs(std::int32_t frame, ModelBoxTracer::Scratch& scratch) {
  build_boxes();
  return box_tables_->get(static_cast<std::size_t>(frame),
                          [&](float* out) { tracer_->compute_frame(frame, scratch, out); });
}

const float* ModelCosts::computed_box_costs(std::int32_t frame) const {
  if (!boxes_built_.load(std::memory_order_acquire)) return nullptr;
  return box_tables_->find(static_cast<std::size_t>(frame));
}

std::int32_t ModelCosts::box_frames_computed() const {
  return boxes_built_.load(std::memory_order_acquire) ? box_tables_->computed() : 0;
}

void ModelCostSource::begin_frame(FrameIndex frame, const Camera&) {
  if (frame.value() < 0 || frame.value() >= costs_->frames()) {
    throw std::invalid_argument("model: frame " + std::to_string(frame.value()) + " is beyond the trace's " +
                                std::to_string(costs_->frames()) + " frames");
  }
  frame_ = frame.value();
  deeper_ = false;
  brick_costs_ = nullptr;
  box_costs_ = nullptr;
}

const float* ModelCostSource::frame_box_costs() {
  if (box_costs_ == nullptr) {
    if (!scratch_) scratch_ = std::make_unique<ModelBoxTracer::Scratch>(costs_->boxes());
    box_costs_ = costs_->box_costs(frame_, *scratch_);
  }
  return box_costs_;
}

double ModelCostSource::job_cost_ms(const JobBox& job) {
  const bool whole = job.level == std::array<std::uint8_t, 3>{0, 0, 0} && job.index == std::array<std::uint32_t, 3>{};
  if (whole && job.brick.value() >= 0 && job.brick.value() < costs_->bricks()) {
    if (brick_costs_ == nullptr && box_costs_ == nullptr) {
      box_costs_ = costs_->computed_box_costs(frame_);
      if (box_costs_ == nullptr && !deeper_) brick_costs_ = costs_->brick_costs(frame_);
    }
    if (brick_costs_ != nullptr) return static_cast<double>(brick_costs_[job.brick.index()]);
  }
  if (index_ == nullptr) {
    index_ = &costs_->box_index();
    shape_ = &costs_->boxes().shape();
  }
  // A whole brick is its brick's first box (core's reachable_boxes lists the root first).
  const std::int32_t i = whole && job.brick.value() >= 0 && job.brick.value() < costs_->bricks()
                             ? shape_->brick_offset[job.brick.index()]
                             : index_->find(job);
  if (i < 0) {
    throw std::invalid_argument("model: no cost for job box " + describe(job) +
                                " (deeper than the trace's depth or not reachable by the split rule)");
  }
  return static_cast<double>(frame_box_costs()[static_cast<std::size_t>(i)]);
}

}  // namespace brickyard
