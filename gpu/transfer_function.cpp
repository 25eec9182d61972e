#include "gpu/transfer_function.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <vector>

namespace brickyard::gpu {

namespace {

struct ControlPoint {
  double value, r, g, b, alpha;  // alpha: opacity per voxel of path
};

constexpr ControlPoint kCt[] = {
    {0.00, 0, 0, 0, 0},
    {0.08, 0, 0, 0, 0},
    {0.14, 0.60, 0.25, 0.20, 0.004},
    {0.22, 0.70, 0.30, 0.25, 0.006},
    {0.26, 0.90, 0.60, 0.40, 0.000},
    {0.30, 0.95, 0.70, 0.45, 0.030},
    {0.36, 0.90, 0.60, 0.40, 0.000},
    {0.42, 0.30, 0.40, 0.90, 0.010},
    {0.55, 0.35, 0.45, 0.95, 0.015},
    {0.65, 0.80, 0.80, 0.75, 0.000},
    {0.80, 1.00, 1.00, 0.95, 0.080},
    {1.00, 1.00, 1.00, 1.00, 0.120},
};
constexpr ControlPoint kMl[] = {
    {0.00, 0, 0, 0, 0},       {0.40, 0.2, 0.3, 0.8, 0}, {0.50, 0.9, 0.8, 0.5, 0.10},
    {0.60, 0.8, 0.2, 0.1, 0}, {1.00, 0, 0, 0, 0},
};
constexpr ControlPoint kRamp[] = {{0.0, 0, 0, 0, 0}, {1.0, 1, 1, 1, 0.05}};

std::span<const ControlPoint> preset(std::string_view name) {
  if (name == "ct") return kCt;
  if (name == "ml") return kMl;
  if (name == "ramp") return kRamp;
  throw std::invalid_argument("transfer function: expected ct, ml or ramp, got '" + std::string(name) + "'");
}

ControlPoint interpolate(std::span<const ControlPoint> pts, double v) {
  if (v <= pts.front().value) return pts.front();
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (v <= pts[i].value) {
      const ControlPoint& a = pts[i - 1];
      const ControlPoint& b = pts[i];
      const double f = (v - a.value) / (b.value - a.value);
      return {v, a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b),
              a.alpha + f * (b.alpha - a.alpha)};
    }
  }
  return pts.back();
}

}  // namespace

TransferFunction make_transfer_function(std::string_view name, double step) {
  if (!(step > 0) || !std::isfinite(step)) {
    throw std::invalid_argument("transfer function: step must be > 0, got " + std::to_string(step));
  }
  const auto pts = preset(name);
  TransferFunction tf{std::string(name), step, {}};
  for (int i = 0; i < kTfEntries; ++i) {
    const ControlPoint c = interpolate(pts, static_cast<double>(i) / (kTfEntries - 1));
    const double a = 1.0 - std::pow(1.0 - std::clamp(c.alpha, 0.0, 1.0), step);
    tf.table[static_cast<std::size_t>(i)] = {static_cast<float>(c.r * a), static_cast<float>(c.g * a),
                                             static_cast<float>(c.b * a), static_cast<float>(a)};
  }
  return tf;
}

std::string describe(const TransferFunction& tf) {
  char step[32];
  std::snprintf(step, sizeof step, "%g", tf.step);
  return tf.name + ": " + std::to_string(kTfEntries) + " entries, opacity per voxel corrected to step " + step;
}

double lipschitz_constant(const TransferFunction& tf) {
  double m = 0;
  for (std::size_t i = 1; i < tf.table.size(); ++i) {
    const TfEntry& a = tf.table[i - 1];
    const TfEntry& b = tf.table[i];
    m = std::max({m, std::abs(double{b.x} - a.x), std::abs(double{b.y} - a.y), std::abs(double{b.z} - a.z),
                  std::abs(double{b.w} - a.w)});
  }
  return m * (kTfEntries - 1);
}

std::array<TfEntry, 2 * kTfEntries> tf_pairs(const TransferFunction& tf) {
  std::array<TfEntry, 2 * kTfEntries> pairs{};
  for (int i = 0; i < kTfEntries; ++i) {
    const TfEntry& a = tf.table[i];
    pairs[2 * i] = a;
    if (i + 1 < kTfEntries) {
      const TfEntry& b = tf.table[i + 1];
      pairs[2 * i + 1] = TfEntry{b.x - a.x, b.y - a.y, b.z - a.z, b.w - a.w};
    }
  }
  return pairs;
}

}  // namespace brickyard::gpu
