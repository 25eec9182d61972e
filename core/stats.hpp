#pragma once
// Confidence intervals of a mean over a few independent repetitions (camera paths): Student's t distribution for
// integer degrees of freedom, computed from its closed-form distribution function, no table.
#include <span>

namespace brickyard {

// P(|T| < t) for Student's t with `dof` ≥ 1 degrees of freedom and t ≥ 0, from Student's finite series in
// θ = atan(t / √dof) (Abramowitz & Stegun 26.7.3/26.7.4): exact to rounding for every integer dof.
double student_t_central_probability(double t, int dof);

// The t with P(|T| < t) = confidence, for confidence in (0, 1) and dof ≥ 1 (0.95 and 9 give 2.2622): bisection on
// student_t_central_probability to a relative 1e-12. Throws std::invalid_argument for arguments out of range.
double student_t_quantile(double confidence, int dof);

struct MeanInterval {
  double mean{0};
  double half_width{0};  // of the two-sided interval; 0 for a single value (no spread is known)
  int count{0};
};

// The mean of `values` and the half-width t·s/√n of its two-sided `confidence` interval, s the sample standard
// deviation (n − 1); count 0 gives mean 0.
MeanInterval mean_interval(std::span<const double> values, double confidence = 0.95);

}  // namespace brickyard
