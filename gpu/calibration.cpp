#include "gpu/calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/camera.hpp"
#include "core/job_tree.hpp"

namespace brickyard::gpu {

namespace {

ErrorStats stats(std::vector<double> e) {
  ErrorStats s;
  s.count = static_cast<std::int64_t>(e.size());
  if (e.empty()) return s;
  double sum = 0;
  for (const double v : e) sum += v;
  s.mean = sum / static_cast<double>(e.size());
  const auto nth = [&e](double q) {
    const auto k = static_cast<std::size_t>(
        std::min<double>(static_cast<double>(e.size() - 1), q * static_cast<double>(e.size())));
    std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(k), e.end());
    return e[k];
  };
  s.median = nth(0.5);
  s.p95 = nth(0.95);
  return s;
}

constexpr int kFeatures = 4;
struct Sample {
  std::array<double, kFeatures> x;  // samples, rays, 1, longest
  double y;                         // measured ms
};

// Least squares over the features in `mask` (bit f: feature f used), weights w_i: minimises Σ w (a·x − y)². Columns
// are scaled to unit mean magnitude first, since samples, rays and 1 differ by eight orders of magnitude.
bool solve_subset(const std::vector<Sample>& data, bool relative, unsigned mask, std::array<double, kFeatures>& coef) {
  std::array<int, kFeatures> cols{};
  int n = 0;
  for (int f = 0; f < kFeatures; ++f) {
    if (mask & (1u << f)) cols[static_cast<std::size_t>(n++)] = f;
  }
  std::array<double, kFeatures> scale{1, 1, 1, 1};
  for (int c = 0; c < n; ++c) {
    double m = 0;
    for (const Sample& s : data) m += std::abs(s.x[static_cast<std::size_t>(cols[c])]);
    scale[static_cast<std::size_t>(c)] = m > 0 ? static_cast<double>(data.size()) / m : 1.0;
  }
  long double a[kFeatures][kFeatures + 1] = {};
  for (const Sample& s : data) {
    const long double w = relative ? 1.0L / (static_cast<long double>(s.y) * s.y) : 1.0L;
    for (int r = 0; r < n; ++r) {
      const long double xr = s.x[static_cast<std::size_t>(cols[r])] * scale[static_cast<std::size_t>(r)];
      for (int c = 0; c < n; ++c)
        a[r][c] += w * xr * s.x[static_cast<std::size_t>(cols[c])] * scale[static_cast<std::size_t>(c)];
      a[r][kFeatures] += w * xr * s.y;
    }
  }
  for (int p = 0; p < n; ++p) {  // Gaussian elimination with partial pivoting
    int best = p;
    for (int r = p + 1; r < n; ++r) {
      if (std::abs(a[r][p]) > std::abs(a[best][p])) best = r;
    }
    if (std::abs(a[best][p]) < 1e-300L) return false;
    for (int c = 0; c <= kFeatures; ++c) std::swap(a[p][c], a[best][c]);
    for (int r = 0; r < n; ++r) {
      if (r == p) continue;
      const long double f = a[r][p] / a[p][p];
      for (int c = p; c <= kFeatures; ++c) a[r][c] -= f * a[p][c];
    }
  }
  coef = {0, 0, 0, 0};
  for (int r = 0; r < n; ++r) {
    const double v = static_cast<double>(a[r][kFeatures] / a[r][r]) * scale[static_cast<std::size_t>(r)];
    if (!(v >= 0) || !std::isfinite(v)) return false;
    coef[static_cast<std::size_t>(cols[r])] = v;
  }
  return true;
}

double loss(const std::vector<Sample>& data, bool relative, const std::array<double, kFeatures>& c) {
  long double l = 0;
  for (const Sample& s : data) {
    const double r = c[0] * s.x[0] + c[1] * s.x[1] + c[2] + c[3] * s.x[3] - s.y;
    l += relative ? (r / s.y) * (r / s.y) : r * r;
  }
  return static_cast<double>(l);
}

CostCoefficients fit(const std::vector<Sample>& data, bool relative) {
  std::array<double, kFeatures> best{0, 0, 0, 0};
  double best_loss = std::numeric_limits<double>::infinity();
  for (unsigned mask = 1; mask < (1u << kFeatures); ++mask) {
    std::array<double, kFeatures> c{};
    if (!solve_subset(data, relative, mask, c)) continue;
    const double l = loss(data, relative, c);
    if (l < best_loss) {
      best_loss = l;
      best = c;
    }
  }
  return {best[0], best[1], best[2], best[3]};
}

std::vector<double> relative_errors(const std::vector<Sample>& data, const CostCoefficients& c) {
  std::vector<double> e;
  e.reserve(data.size());
  for (const Sample& s : data) {
    e.push_back(std::abs(c.alpha * s.x[0] + c.beta * s.x[1] + c.gamma + c.delta * s.x[3] - s.y) / s.y);
  }
  return e;
}

}  // namespace

Calibration calibrate(const Trace& trace, int fit_frames, int heldout_frames, int subsample) {
  return calibrate(trace, fit_frames, heldout_frames, subsample,
                   [&](const Camera& cam, std::span<const Box3> boxes, std::span<RayStats> out) {
                     trace_boxes(cam, boxes, trace.header.step, subsample, out);
                   });
}

Calibration calibrate(const Trace& trace, int fit_frames, int heldout_frames, int subsample,
                      const BoxFeatures& features) {
  if (fit_frames < 1 || heldout_frames < 0 || fit_frames + heldout_frames > trace.frames) {
    throw std::invalid_argument("calibrate: " + std::to_string(fit_frames) + " + " + std::to_string(heldout_frames) +
                                " frames requested, the trace has " + std::to_string(trace.frames));
  }
  const TraceHeader& h = trace.header;
  const BrickGrid grid(h.volume, h.brick_size);
  std::vector<CameraPose> poses = trace.poses;
  if (poses.empty()) {
    CameraPathParams p = h.camera;
    p.volume = h.volume;
    poses = camera_path(p);
  }
  std::vector<Box3> boxes;
  for (const JobBox& b : trace.boxes) boxes.push_back(to_world(job_voxels(grid, b)));
  std::vector<RayStats> stats_out(boxes.size());
  std::vector<Sample> fit_data, held_data;
  for (int f = 0; f < fit_frames + heldout_frames; ++f) {
    const Camera cam = make_camera(poses[static_cast<std::size_t>(f)], h.fov_y_deg, h.image_width, h.image_height);
    features(cam, boxes, stats_out);
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      const double y = trace.cost(f, b);
      if (!(y > 0)) continue;
      (f < fit_frames ? fit_data : held_data)
          .push_back({{stats_out[b].samples, stats_out[b].rays, 1.0, stats_out[b].longest}, y});
    }
  }
  if (fit_data.size() < 3) {
    throw std::invalid_argument("calibrate: the first " + std::to_string(fit_frames) + " frames hold " +
                                std::to_string(fit_data.size()) +
                                " jobs with a measured cost > 0; fitting three coefficients needs at least 3");
  }
  Calibration c;
  c.fit_frames = fit_frames;
  c.heldout_frames = heldout_frames;
  c.subsample = subsample;
  c.relative = fit(fit_data, true);
  c.absolute = fit(fit_data, false);
  c.fit_error = stats(relative_errors(fit_data, c.relative));
  c.heldout_error = stats(relative_errors(held_data, c.relative));
  c.absolute_fit_error = stats(relative_errors(fit_data, c.absolute));
  c.absolute_heldout_error = stats(relative_errors(held_data, c.absolute));
  const bool held_out = !held_data.empty();
  const double relative_median = held_out ? c.heldout_error.median : c.fit_error.median;
  const double absolute_median = held_out ? c.absolute_heldout_error.median : c.absolute_fit_error.median;
  c.recommended = absolute_median < relative_median ? CalibrationFit::absolute : CalibrationFit::relative;
  return c;
}

PredictionStats previous_frame_prediction(const Trace& trace) {
  std::vector<double> per_job, per_total;
  double prev_total = 0;
  for (std::int32_t f = 0; f < trace.frames; ++f) {
    double total = 0;
    for (std::size_t b = 0; b + 1 < trace.brick_offset.size(); ++b) {
      total += trace.cost(f, static_cast<std::size_t>(trace.brick_offset[b]));
    }
    if (f > 0) {
      for (std::size_t i = 0; i < trace.boxes.size(); ++i) {
        const double now = trace.cost(f, i);
        if (now > 0) per_job.push_back(std::abs(trace.cost(f - 1, i) - now) / now);
      }
      if (total > 0) per_total.push_back(std::abs(prev_total - total) / total);
    }
    prev_total = total;
  }
  return {stats(std::move(per_job)), stats(std::move(per_total))};
}

}  // namespace brickyard::gpu
