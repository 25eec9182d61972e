#include "gpu/cpu_raycaster.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>

#include "core/cost_model.hpp"
#include "gpu/parallel.hpp"

namespace brickyard::gpu {

namespace {

template <class R>
V3<R> v3(double x, double y, double z) {
  return {static_cast<R>(x), static_cast<R>(y), static_cast<R>(z)};
}

// Per-sample slack of the texture unit beyond the 8-bit weights: the coordinate's own rounding (a few float ulps of
// a coordinate ≤ 2^14, i.e. well under 1e-3 voxel).
constexpr double kWeightError = 3.0 / 256.0 + 1e-3;

template <class R>
SubImage render(const BrickVoxels& brick, const Camera& cam, const VoxelBox& box, const RenderSettings& settings,
                std::vector<float>* bound, int threads) {
  const ScreenRect rect = screen_footprint(cam, to_world(box));
  SubImage sub{rect, {}};
  const int w = std::max(rect.x1 - rect.x0, 0), h = std::max(rect.y1 - rect.y0, 0);
  sub.pixels.assign(static_cast<std::size_t>(w) * h, Pixel{0, 0, 0, 0});
  if (bound) bound->assign(sub.pixels.size(), 0.0f);
  const RayCamera<R> rc = to_ray_camera<R>(cam);
  const V3<R> lo =
      v3<R>(static_cast<double>(box.lo[0]), static_cast<double>(box.lo[1]), static_cast<double>(box.lo[2]));
  const V3<R> hi =
      v3<R>(static_cast<double>(box.hi[0]), static_cast<double>(box.hi[1]), static_cast<double>(box.hi[2]));
  // Texture coordinates of the brick: world minus the brick's origin plus the ghost voxel.
  const V3<R> origin_tex =
      rc.eye - v3<R>(static_cast<double>(brick.box.lo[0] - 1), static_cast<double>(brick.box.lo[1] - 1),
                     static_cast<double>(brick.box.lo[2] - 1));
  const R step = static_cast<R>(settings.step);
  const R inv_step = R(1) / step;
  const R t_stop = static_cast<R>(ert_transmittance(settings));
  const double lip = bound ? lipschitz_constant(settings.tf) : 0.0;
  const auto at = [&brick](int i, int j, int k) { return brick.at(i, j, k); };
  // One row per index: every pixel is computed alike whichever thread takes its row.
  parallel_for(h, threads, [&](std::int64_t row) {
    const auto y = static_cast<int>(row);
    for (int x = 0; x < w; ++x) {
      const V3<R> d = pixel_ray_dir(rc, rect.x0 + x, rect.y0 + y);
      Rgba<R> acc{0, 0, 0, 0};
      R trans = 1;
      double err_sum = 0, colour_sum = 0;
      R t_in, t_out;
      if (ray_box(rc.eye, d, lo, hi, t_in, t_out)) {
        int k0, k1;
        lattice_range(t_in, t_out, inv_step, k0, k1);
        for (int k = k0; k < k1; ++k) {
          const R t = static_cast<R>(k) * step;
          const V3<R> p = ray_point(origin_tex, d, t);
          const R v = trilinear<R>(at, p.x, p.y, p.z);
          const Rgba<R> s = tf_lookup<R>(settings.tf.table.data(), v);
          composite_sample(acc, trans, s);
          if (bound) {
            const R fu = p.x - R(0.5), fv = p.y - R(0.5), fw = p.z - R(0.5);
            const int i = static_cast<int>(std::floor(fu)), j = static_cast<int>(std::floor(fv)),
                      kk = static_cast<int>(std::floor(fw));
            float vmin = at(i, j, kk), vmax = vmin;
            for (int c = 1; c < 8; ++c) {
              const float val = at(i + (c & 1), j + ((c >> 1) & 1), kk + ((c >> 2) & 1));
              vmin = std::min(vmin, val);
              vmax = std::max(vmax, val);
            }
            err_sum += lip * (kWeightError * (vmax - vmin) + 1e-6);
            colour_sum += std::max({double(s.r), double(s.g), double(s.b), double(s.a)});
          }
          if (trans <= t_stop) break;
        }
      }
      const std::size_t idx = static_cast<std::size_t>(y) * w + x;
      sub.pixels[idx] = {static_cast<float>(acc.r), static_cast<float>(acc.g), static_cast<float>(acc.b),
                         static_cast<float>(R(1) - trans)};
      if (bound) (*bound)[idx] = static_cast<float>(err_sum * (1.0 + colour_sum + err_sum) + 1e-6);
    }
  });
  return sub;
}

std::string extent_text(Extent3 e) {
  return std::to_string(e.x) + "x" + std::to_string(e.y) + "x" + std::to_string(e.z);
}

void check_extent(const BrickGrid& grid, Extent3 extent, const std::string& whose) {
  if (!(grid.volume() == extent)) {
    throw std::invalid_argument("CpuRaycaster: the brick grid's volume " + extent_text(grid.volume()) + " is not " +
                                whose + " " + extent_text(extent));
  }
}

}  // namespace

CpuRaycaster::CpuRaycaster(const HostVolume& volume, const BrickGrid& grid) : grid_(grid) {
  check_extent(grid, volume.extent, "the volume's");
  bricks_.resize(static_cast<std::size_t>(grid.brick_count()));
  slot_.resize(static_cast<std::size_t>(grid.brick_count()));
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) slot_[static_cast<std::size_t>(b)] = b;
  parallel_for(grid.brick_count(), hardware_threads(), [&](std::int64_t b) {
    bricks_[static_cast<std::size_t>(b)] = extract_brick(volume, grid.voxels(BrickId(static_cast<std::int32_t>(b))));
  });
}

CpuRaycaster::CpuRaycaster(const BrickGrid& grid, const ProceduralSpec& spec, VoxelType type,
                           std::span<const BrickId> bricks)
    : grid_(grid) {
  hold(bricks, [&](const VoxelBox& box) { return generate_brick(spec, grid.volume(), type, box); });
}

CpuRaycaster::CpuRaycaster(const BrickGrid& grid, const VolumeFile& file, std::span<const BrickId> bricks)
    : grid_(grid) {
  check_extent(grid, file.extent, file.path + "'s");
  hold(bricks, [&](const VoxelBox& box) { return read_brick(file, box); });
}

void CpuRaycaster::hold(std::span<const BrickId> bricks, const std::function<BrickVoxels(const VoxelBox&)>& load) {
  slot_.assign(static_cast<std::size_t>(grid_.brick_count()), -1);
  bricks_.reserve(bricks.size());
  for (const BrickId b : bricks) {
    if (b.value() < 0 || b.value() >= grid_.brick_count()) {
      throw std::invalid_argument("CpuRaycaster: brick " + std::to_string(b.value()) + " is not in the grid");
    }
    if (slot_[b.index()] >= 0) continue;
    slot_[b.index()] = static_cast<std::int32_t>(bricks_.size());
    bricks_.push_back(load(grid_.voxels(b)));
  }
}

void CpuRaycaster::set_threads(int threads) {
  if (threads < 1) throw std::invalid_argument("CpuRaycaster: threads must be >= 1, got " + std::to_string(threads));
  threads_ = threads;
}

std::int64_t CpuRaycaster::brick_bytes() const {
  std::int64_t bytes = 0;
  for (const BrickVoxels& b : bricks_) bytes += static_cast<std::int64_t>(b.values.size() * sizeof(float));
  return bytes;
}

const BrickVoxels& CpuRaycaster::brick(BrickId b) const {
  if (b.value() < 0 || b.value() >= grid_.brick_count()) {
    throw std::invalid_argument("render_job: brick " + std::to_string(b.value()) + " is not in the grid");
  }
  const std::int32_t slot = slot_[b.index()];
  if (slot < 0) throw std::invalid_argument("render_job: brick " + std::to_string(b.value()) + " is not held here");
  return bricks_[static_cast<std::size_t>(slot)];
}

SubImage CpuRaycaster::render_job(const Camera& cam, const JobSpec& job, const RenderSettings& settings,
                                  Precision precision, std::vector<float>* error_bound) const {
  return render_rows(cam, job, settings, precision, error_bound, threads_);
}

SubImage CpuRaycaster::render_rows(const Camera& cam, const JobSpec& job, const RenderSettings& settings,
                                   Precision precision, std::vector<float>* error_bound, int threads) const {
  const BrickVoxels& brick = this->brick(job.brick);
  for (int a = 0; a < 3; ++a) {
    if (job.box.lo[a] < brick.box.lo[a] || job.box.hi[a] > brick.box.hi[a] || job.box.lo[a] >= job.box.hi[a]) {
      throw std::invalid_argument("render_job: the job box is empty or leaves brick " +
                                  std::to_string(job.brick.value()) + " on axis " + std::to_string(a));
    }
  }
  if (precision == Precision::double_) return render<double>(brick, cam, job.box, settings, nullptr, threads);
  return render<float>(brick, cam, job.box, settings, error_bound, threads);
}

Image CpuRaycaster::render_frame(const Camera& cam, std::span<const JobSpec> jobs, const RenderSettings& settings,
                                 Precision precision, const FrameOptions& options) const {
  std::vector<SubImage> subs(jobs.size());
  std::vector<VoxelBox> boxes;
  boxes.reserve(jobs.size());
  for (const JobSpec& j : jobs) boxes.push_back(j.box);
  std::mutex progress_mutex;
  std::size_t done = 0;
  parallel_for(static_cast<std::int64_t>(jobs.size()), threads_, [&](std::int64_t j) {
    const auto k = static_cast<std::size_t>(j);
    subs[k] = render_rows(cam, jobs[k], settings, precision, nullptr, 1);
    if (options.job_done) {
      const std::lock_guard lock(progress_mutex);
      options.job_done(k, ++done);
    }
  });
  return composite(cam.width, cam.height, subs, visibility_order(boxes, cam.eye));
}

std::int64_t CpuRaycaster::count_samples(const Camera& cam, const JobSpec& job, double step) const {
  return count_job_samples(cam, job, step);
}

std::int64_t count_job_samples(const Camera& cam, const JobSpec& job, double step) {
  const ScreenRect rect = screen_footprint(cam, to_world(job.box));
  const RayCamera<float> rc = to_ray_camera<float>(cam);
  const V3<float> lo = v3<float>(static_cast<double>(job.box.lo[0]), static_cast<double>(job.box.lo[1]),
                                 static_cast<double>(job.box.lo[2]));
  const V3<float> hi = v3<float>(static_cast<double>(job.box.hi[0]), static_cast<double>(job.box.hi[1]),
                                 static_cast<double>(job.box.hi[2]));
  const float inv_step = 1.0f / static_cast<float>(step);
  std::int64_t n = 0;
  for (int y = rect.y0; y < rect.y1; ++y) {
    for (int x = rect.x0; x < rect.x1; ++x) {
      const V3<float> d = pixel_ray_dir(rc, x, y);
      float t_in, t_out;
      if (!ray_box(rc.eye, d, lo, hi, t_in, t_out)) continue;
      int k0, k1;
      lattice_range(t_in, t_out, inv_step, k0, k1);
      n += k1 - k0;
    }
  }
  return n;
}

std::vector<JobSpec> brick_jobs(const BrickGrid& grid) {
  std::vector<JobSpec> jobs;
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) jobs.push_back({BrickId(b), grid.voxels(BrickId(b))});
  return jobs;
}

}  // namespace brickyard::gpu
