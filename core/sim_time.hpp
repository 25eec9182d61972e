#pragma once
// Simulated time: an integer count of nanoseconds, so runs are reproducible bit for bit.
#include <cmath>
#include <compare>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/number_text.hpp"

namespace brickyard {

// A duration or time beyond what SimTime holds: the costs or the network of the configuration are far out.
class SimTimeOverflow : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class SimTime {
 public:
  constexpr SimTime() = default;
  static constexpr SimTime from_ns(std::int64_t ns) { return SimTime(ns); }
  // Rounds to the nearest nanosecond; the one place where a floating-point duration enters simulated time. Throws
  // SimTimeOverflow for a duration that is not finite or beyond ±2^62 ns (146 years), so that no sum of a few
  // of them wraps around silently.
  static SimTime from_ms(double ms) { return from_scaled(ms * 1e6); }
  static SimTime from_ns_rounded(double ns) { return from_scaled(ns); }
  static SimTime from_s(double s) { return from_scaled(s * 1e9); }
  static constexpr SimTime zero() { return SimTime(0); }
  static constexpr SimTime max() { return SimTime(std::numeric_limits<std::int64_t>::max()); }

  [[nodiscard]] constexpr std::int64_t ns() const { return ns_; }
  [[nodiscard]] constexpr double ms() const { return static_cast<double>(ns_) * 1e-6; }
  [[nodiscard]] constexpr double s() const { return static_cast<double>(ns_) * 1e-9; }

  constexpr auto operator<=>(const SimTime&) const = default;
  constexpr SimTime& operator+=(SimTime o) {
    ns_ = checked(ns_, o.ns_);
    return *this;
  }
  constexpr SimTime& operator-=(SimTime o) {
    ns_ -= o.ns_;
    return *this;
  }
  friend constexpr SimTime operator+(SimTime a, SimTime b) { return SimTime(checked(a.ns_, b.ns_)); }
  friend constexpr SimTime operator-(SimTime a, SimTime b) { return SimTime(a.ns_ - b.ns_); }

 private:
  constexpr explicit SimTime(std::int64_t ns) : ns_(ns) {}
  [[noreturn]] static void overflow(const std::string& what) {
    throw SimTimeOverflow("simulated time: " + what + " does not fit the simulated clock (146 years in nanoseconds)");
  }
  static SimTime from_scaled(double ns) {
    if (!(std::abs(ns) <= 0x1p62)) overflow("a duration of " + number_text(ns * 1e-6) + " ms");
    return SimTime(static_cast<std::int64_t>(std::llround(ns)));
  }
  static constexpr std::int64_t checked(std::int64_t a, std::int64_t b) {
    std::int64_t sum = 0;
    if (__builtin_add_overflow(a, b, &sum))
      overflow("a time of " + std::to_string(a) + " + " + std::to_string(b) + " ns");
    return sum;
  }
  std::int64_t ns_{0};
};

}  // namespace brickyard
