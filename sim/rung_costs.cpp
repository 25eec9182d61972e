#include "sim/rung_costs.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace brickyard {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The opacity table's value at v, linearly interpolated (as the raycaster's tf_lookup does).
double opacity_at(const std::vector<double>& table, double v) {
  const auto last = static_cast<double>(table.size() - 1);
  const double x = std::clamp(v, 0.0, 1.0) * last;
  const auto i = std::min(static_cast<std::size_t>(x), table.size() >= 2 ? table.size() - 2 : 0);
  if (table.size() < 2) return table[0];
  const double f = x - static_cast<double>(i);
  return table[i] + f * (table[i + 1] - table[i]);
}

// A ray's optical depth τ(t) from its entry into the volume: piecewise linear between the cell crossings t[i], with
// τ(t[i]) = tau[i]. Empty when the ray misses the volume.
struct Profile {
  std::size_t begin{0}, count{0};
};

class Profiles {
 public:
  Profiles(const Camera& cam, const OpacityGrid* grid, int blocks) : cam_(cam), grid_(grid), index_(blocks) {}

  // The profile of the ray `dir` of block `b`, walked once.
  const Profile& of(std::size_t b, Vec3 dir) {
    if (!index_[b].done) {
      index_[b].done = true;
      index_[b].p = walk(dir);
    }
    return index_[b].p;
  }
  // τ at t (0 before the entry; the last value after the exit).
  [[nodiscard]] double tau_at(const Profile& p, double t) const {
    if (p.count == 0) return 0;
    const auto t0 = t_.begin() + static_cast<std::ptrdiff_t>(p.begin);
    const auto t1 = t0 + static_cast<std::ptrdiff_t>(p.count);
    const auto it = std::upper_bound(t0, t1, t);
    if (it == t0) return 0;
    if (it == t1) return tau_[p.begin + p.count - 1];
    const auto i = static_cast<std::size_t>(it - t_.begin());
    const double f = (t - t_[i - 1]) / (t_[i] - t_[i - 1]);
    return tau_[i - 1] + f * (tau_[i] - tau_[i - 1]);
  }
  // The first t at which τ reaches `depth` (+inf when the ray never does).
  [[nodiscard]] double t_at(const Profile& p, double depth) const {
    if (p.count == 0 || tau_[p.begin + p.count - 1] < depth) return kInf;
    const auto d0 = tau_.begin() + static_cast<std::ptrdiff_t>(p.begin);
    const auto it = std::lower_bound(d0, d0 + static_cast<std::ptrdiff_t>(p.count), depth);
    const auto i = static_cast<std::size_t>(it - tau_.begin());
    if (it == d0) return t_[i];
    const double f = (depth - tau_[i - 1]) / (tau_[i] - tau_[i - 1]);
    return t_[i - 1] + f * (t_[i] - t_[i - 1]);
  }

 private:
  // 3D DDA through the cells (Amanatides & Woo), accumulating extinction × length.
  Profile walk(Vec3 dir) {
    const Extent3 e = grid_->extent();
    const Box3 volume{{0, 0, 0}, {static_cast<double>(e.x), static_cast<double>(e.y), static_cast<double>(e.z)}};
    double t_in = 0, t_out = 0;
    if (!intersect_ray_box(cam_.eye, dir, volume, t_in, t_out)) return {};
    const double c = grid_->cell();
    const std::array<double, 3> o{cam_.eye.x, cam_.eye.y, cam_.eye.z};
    const std::array<double, 3> d{dir.x, dir.y, dir.z};
    const double t_mid = t_in + 1e-9 * (t_out - t_in);
    std::array<std::int32_t, 3> cell{}, step{};
    std::array<double, 3> t_next{}, t_delta{};
    for (int a = 0; a < 3; ++a) {
      const double p = o[static_cast<std::size_t>(a)] + d[static_cast<std::size_t>(a)] * t_mid;
      const std::int32_t n = grid_->cells()[static_cast<std::size_t>(a)];
      cell[static_cast<std::size_t>(a)] = std::clamp(static_cast<std::int32_t>(std::floor(p / c)), 0, n - 1);
      const double da = d[static_cast<std::size_t>(a)];
      if (da > 0) {
        step[static_cast<std::size_t>(a)] = 1;
        t_next[static_cast<std::size_t>(a)] =
            ((cell[static_cast<std::size_t>(a)] + 1) * c - o[static_cast<std::size_t>(a)]) / da;
        t_delta[static_cast<std::size_t>(a)] = c / da;
      } else if (da < 0) {
        step[static_cast<std::size_t>(a)] = -1;
        t_next[static_cast<std::size_t>(a)] =
            (cell[static_cast<std::size_t>(a)] * c - o[static_cast<std::size_t>(a)]) / da;
        t_delta[static_cast<std::size_t>(a)] = -c / da;
      } else {
        step[static_cast<std::size_t>(a)] = 0;
        t_next[static_cast<std::size_t>(a)] = kInf;
        t_delta[static_cast<std::size_t>(a)] = kInf;
      }
    }
    Profile p{t_.size(), 0};
    double t = t_in, tau = 0;
    t_.push_back(t);
    tau_.push_back(tau);
    while (t < t_out) {
      int a = 0;
      if (t_next[1] < t_next[static_cast<std::size_t>(a)]) a = 1;
      if (t_next[2] < t_next[static_cast<std::size_t>(a)]) a = 2;
      const double t_end = std::min(t_next[static_cast<std::size_t>(a)], t_out);
      tau += static_cast<double>(grid_->extinction(cell[0], cell[1], cell[2])) * (t_end - t);
      t = t_end;
      t_.push_back(t);
      tau_.push_back(tau);
      cell[static_cast<std::size_t>(a)] += step[static_cast<std::size_t>(a)];
      t_next[static_cast<std::size_t>(a)] += t_delta[static_cast<std::size_t>(a)];
      const std::int32_t ca = cell[static_cast<std::size_t>(a)];
      if (ca < 0 || ca >= grid_->cells()[static_cast<std::size_t>(a)]) break;
    }
    p.count = t_.size() - p.begin;
    return p;
  }

  struct Entry {
    bool done{false};
    Profile p;
  };
  const Camera& cam_;
  const OpacityGrid* grid_;
  std::vector<Entry> index_;
  std::vector<double> t_, tau_;
};

}  // namespace

OpacityGrid::OpacityGrid(const ContentVolume& volume, int cell, int samples, double step, int threads)
    : extent_(volume.extent), cell_(cell) {
  const auto start = std::chrono::steady_clock::now();
  if (cell < 1 || samples < 1 || samples > cell) {
    throw std::invalid_argument(
        "opacity grid: expected a cell of at least 1 voxel and 1 to cell samples per edge, got "
        "cell " +
        std::to_string(cell) + ", samples " + std::to_string(samples));
  }
  if (volume.opacity.empty() || !(step > 0) || !volume.value) {
    throw std::invalid_argument("opacity grid: needs a value function, an opacity table and a step > 0");
  }
  const std::array<std::int64_t, 3> n{extent_.x, extent_.y, extent_.z};
  for (int a = 0; a < 3; ++a) cells_[static_cast<std::size_t>(a)] = static_cast<std::int32_t>((n[a] + cell - 1) / cell);
  const std::size_t total =
      static_cast<std::size_t>(cells_[0]) * static_cast<std::size_t>(cells_[1]) * static_cast<std::size_t>(cells_[2]);
  sigma_.assign(total, 0.0f);
  const auto fill_slab = [&](std::int32_t z0, std::int32_t z1) {
    for (std::int32_t cz = z0; cz < z1; ++cz) {
      for (std::int32_t cy = 0; cy < cells_[1]; ++cy) {
        for (std::int32_t cx = 0; cx < cells_[0]; ++cx) {
          const std::array<std::int64_t, 3> lo{std::int64_t{cx} * cell, std::int64_t{cy} * cell,
                                               std::int64_t{cz} * cell};
          std::array<std::int64_t, 3> len{};
          for (int a = 0; a < 3; ++a) len[static_cast<std::size_t>(a)] = std::min<std::int64_t>(cell, n[a] - lo[a]);
          const int sx = static_cast<int>(std::min<std::int64_t>(samples, len[0]));
          const int sy = static_cast<int>(std::min<std::int64_t>(samples, len[1]));
          const int sz = static_cast<int>(std::min<std::int64_t>(samples, len[2]));
          // Sample m of a cell [lo, lo + len) along an axis: voxel lo + (2m + 1)·len / (2·samples), evenly spread.
          double sum = 0;
          for (int mz = 0; mz < sz; ++mz) {
            for (int my = 0; my < sy; ++my) {
              for (int mx = 0; mx < sx; ++mx) {
                const double v =
                    volume.value(lo[0] + (2 * mx + 1) * len[0] / (2 * sx), lo[1] + (2 * my + 1) * len[1] / (2 * sy),
                                 lo[2] + (2 * mz + 1) * len[2] / (2 * sz));
                const double alpha = std::min(opacity_at(volume.opacity, v), 1.0 - 1e-12);
                sum += -std::log1p(-alpha);
              }
            }
          }
          sigma_[static_cast<std::size_t>(cx + cells_[0] * (cy + static_cast<std::int64_t>(cells_[1]) * cz))] =
              static_cast<float>(sum / (static_cast<double>(sx) * sy * sz) / step);
        }
      }
    }
  };
  const int t = std::clamp(threads, 1, std::max(1, static_cast<int>(cells_[2])));
  std::vector<std::thread> pool;
  for (int i = 1; i < t; ++i) {
    pool.emplace_back(fill_slab, static_cast<std::int32_t>(std::int64_t{cells_[2]} * i / t),
                      static_cast<std::int32_t>(std::int64_t{cells_[2]} * (i + 1) / t));
  }
  fill_slab(0, static_cast<std::int32_t>(cells_[2] / t));
  for (auto& th : pool) th.join();
  build_wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double termination_depth(double ert_opacity) { return ert_opacity >= 1.0 ? kInf : -std::log1p(-ert_opacity); }

void trace_boxes_content(const Camera& cam, std::span<const Box3> boxes, double step, int subsample,
                         const OpacityGrid* grid, double stop_depth, std::span<RayStats> out) {
  if (!(step > 0) || subsample < 1 || out.size() != boxes.size()) {
    throw std::invalid_argument("trace_boxes_content: expected step > 0, subsample >= 1 and one output per box");
  }
  const BlockAxis bx{subsample, cam.width}, by{subsample, cam.height};
  const double scale = cam.pixel_scale();
  const bool stops = grid != nullptr && std::isfinite(stop_depth);
  Profiles profiles(cam, stops ? grid : nullptr, stops ? bx.count() * by.count() : 0);
  const double inv_step = 1.0 / step;
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    RayStats s;
    double most = 0;
    const ScreenRect rect = screen_footprint(cam, boxes[b], scale);
    if (rect.pixels() > 0) {
      const auto [i0, i1] = bx.near(rect.x0, rect.x1);
      const auto [j0, j1] = by.near(rect.y0, rect.y1);
      for (int j = j0; j < j1; ++j) {
        for (int i = i0; i < i1; ++i) {
          const Vec3 dir = normalize(cam.image_dir(bx.centre(i), by.centre(j), scale));
          double t_in = 0, t_out = 0;
          if (!intersect_ray_box(cam.eye, dir, boxes[b], t_in, t_out)) continue;
          const double k_in = std::ceil(t_in * inv_step);
          double k_out = std::ceil(t_out * inv_step);
          if (stops) {
            const Profile& p = profiles.of(static_cast<std::size_t>(j) * bx.count() + i, dir);
            const double t_stop = profiles.t_at(p, profiles.tau_at(p, t_in) + stop_depth);
            // The raycaster takes the sample that crosses the threshold, then stops.
            if (std::isfinite(t_stop)) k_out = std::min(k_out, std::ceil(t_stop * inv_step) + 1);
          }
          const auto weight = static_cast<double>(bx.pixels(i) * by.pixels(j));
          s.rays += weight;
          s.samples += weight * std::max(0.0, k_out - k_in);
          most = std::max(most, k_out - k_in);
        }
      }
    }
    s.longest = most;
    out[b] = s;
  }
}

void rung_features(const RungParams& params, const Camera& cam, std::span<const Box3> boxes, std::span<RayStats> out) {
  if (params.kind == RungKind::closed_form) {
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      out[b] = estimate_box(cam, boxes[b], params.step);
      if (out[b].rays <= 0) continue;
      // The longest ray: the chord through the box's centre along the view of it (a box seen along an axis is as
      // deep as it is long; seen along a diagonal, up to its diagonal).
      const Vec3 size = boxes[b].hi - boxes[b].lo;
      const Vec3 w = normalize(0.5 * (boxes[b].lo + boxes[b].hi) - cam.eye);
      double chord = std::numeric_limits<double>::infinity();
      if (std::abs(w.x) > 0) chord = std::min(chord, size.x / std::abs(w.x));
      if (std::abs(w.y) > 0) chord = std::min(chord, size.y / std::abs(w.y));
      if (std::abs(w.z) > 0) chord = std::min(chord, size.z / std::abs(w.z));
      out[b].longest = std::ceil(chord / params.step);
    }
    return;
  }
  trace_boxes_content(cam, boxes, params.step, params.subsample, params.grid.get(), params.stop_depth, out);
}

RungCosts::RungCosts(const RungParams& params) : params_(params) {
  if (!(params.camera.volume == params.volume)) {
    throw std::invalid_argument("rung costs: the camera path's volume is not the scene's");
  }
  if (params.kind == RungKind::content && !params.grid) {
    throw std::invalid_argument("rung costs: the content rung needs an opacity grid");
  }
  poses_ = camera_path(params.camera);
  const BrickGrid grid(params.volume, params.brick_size);
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    shape_.brick_offset.push_back(static_cast<std::int32_t>(shape_.boxes.size()));
    for (const JobBox& box : reachable_boxes(grid, BrickId(b), params.limits.max_depth, params.limits)) {
      shape_.boxes.push_back(box);
      world_.push_back(to_world(job_voxels(grid, box)));
    }
  }
  shape_.brick_offset.push_back(static_cast<std::int32_t>(shape_.boxes.size()));
  shape_.frames = static_cast<std::int32_t>(poses_.size());
  index_ = std::make_unique<BoxIndex>(shape_);
  const std::size_t bytes = poses_.size() * shape_.boxes.size() * sizeof(float);
  tables_ = std::make_unique<FrameTables>(poses_.size(), shape_.boxes.size(), bytes <= ModelCosts::kEagerBytes);
}

const float* RungCosts::frame_costs(std::int32_t frame) {
  return tables_->get(static_cast<std::size_t>(frame), [&](float* out) {
    const Camera cam = make_camera(poses_[static_cast<std::size_t>(frame)], params_.fov_y_deg, params_.image_width,
                                   params_.image_height);
    std::vector<RayStats> stats(world_.size());
    rung_features(params_, cam, world_, stats);
    for (std::size_t b = 0; b < stats.size(); ++b)
      out[b] = static_cast<float>(job_cost(params_.coefficients, stats[b]));
  });
}

void RungCostSource::begin_frame(FrameIndex frame, const Camera&) {
  if (frame.value() < 0 || frame.value() >= static_cast<std::int32_t>(costs_->poses().size())) {
    throw std::invalid_argument(std::string(name()) + ": frame " + std::to_string(frame.value()) +
                                " is beyond the path's " + std::to_string(costs_->poses().size()) + " frames");
  }
  frame_costs_ = costs_->frame_costs(frame.value());
}

double RungCostSource::job_cost_ms(const JobBox& job) {
  const std::int32_t i = costs_->index().find(job);
  if (i < 0) {
    throw std::invalid_argument(std::string(name()) + ": no cost for job box " + describe(job) +
                                " (deeper than policy.max_depth or not reachable by the split rule)");
  }
  return static_cast<double>(frame_costs_[static_cast<std::size_t>(i)]);
}

}  // namespace brickyard
