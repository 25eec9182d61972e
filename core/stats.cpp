#include "core/stats.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace brickyard {

double student_t_central_probability(double t, int dof) {
  if (dof < 1)
    throw std::invalid_argument("student_t_central_probability: dof must be >= 1, got " + std::to_string(dof));
  if (!(t >= 0.0)) throw std::invalid_argument("student_t_central_probability: t must be >= 0");
  if (std::isinf(t)) return 1.0;
  const double theta = std::atan(t / std::sqrt(static_cast<double>(dof)));
  const double s = std::sin(theta);
  const double c2 = std::cos(theta) * std::cos(theta);
  if (dof % 2 == 0) {
    // sin θ · (1 + 1/2 cos²θ + 1·3/(2·4) cos⁴θ + … + 1·3…(dof−3)/(2·4…(dof−2)) cos^(dof−2)θ)
    double term = 1.0, sum = 1.0;
    for (int k = 2; k <= dof - 2; k += 2) {
      term *= c2 * (k - 1) / k;
      sum += term;
    }
    return s * sum;
  }
  // 2/π · (θ + sin θ cos θ · (1 + 2/3 cos²θ + … + 2·4…(dof−3)/(1·3…(dof−2)) cos^(dof−3)θ)); dof = 1: 2θ/π
  double sum = 0.0;
  if (dof > 1) {
    double term = 1.0;
    sum = 1.0;
    for (int k = 3; k <= dof - 2; k += 2) {
      term *= c2 * (k - 1) / k;
      sum += term;
    }
  }
  return 2.0 / std::numbers::pi * (theta + s * std::cos(theta) * sum);
}

double student_t_quantile(double confidence, int dof) {
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("student_t_quantile: confidence must be in (0, 1)");
  if (dof < 1) throw std::invalid_argument("student_t_quantile: dof must be >= 1, got " + std::to_string(dof));
  double lo = 0.0, hi = 1.0;
  while (student_t_central_probability(hi, dof) < confidence) hi *= 2.0;
  while (hi - lo > 1e-12 * hi) {
    const double mid = 0.5 * (lo + hi);
    (student_t_central_probability(mid, dof) < confidence ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

MeanInterval mean_interval(std::span<const double> values, double confidence) {
  MeanInterval m;
  m.count = static_cast<int>(values.size());
  if (values.empty()) return m;
  double sum = 0.0;
  for (const double v : values) sum += v;
  m.mean = sum / static_cast<double>(values.size());
  if (values.size() < 2) return m;
  double squares = 0.0;
  for (const double v : values) squares += (v - m.mean) * (v - m.mean);
  const double sd = std::sqrt(squares / static_cast<double>(values.size() - 1));
  m.half_width = student_t_quantile(confidence, m.count - 1) * sd / std::sqrt(static_cast<double>(values.size()));
  return m;
}

}  // namespace brickyard
