#pragma once
// A progress bar with ETA for stderr, drawn only when stderr is a terminal (never into logs or pipes).
#include <chrono>
#include <cstdint>

namespace brickyard {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), start_(std::chrono::steady_clock::now()) {}
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar() { finish(); }

  // Redraws at most every 100 ms.
  void update(std::int64_t done, std::int64_t total);
  // Clears the bar's line.
  void finish();

 private:
  bool enabled_;
  bool drawn_{false};
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace brickyard
