#pragma once
// Progress on stderr for long runs (a sweep's points, a trace capture's frames), drawn in place only when stderr is a
// terminal and only once the run has taken a few seconds; logs and pipes get the callers' one line per point instead.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace brickyard {

// What the line says, computed from counts and times alone (so it can be tested without a clock).
struct ProgressState {
  double elapsed_s{0};          // since the run started
  std::int64_t frames_done{0};  // over all points
  std::int64_t frames_total{0};
  std::int64_t points_done{0};
  std::int64_t points_total{0};  // 0: one task, no point count shown
  // The first frame's report: (seconds since the start, frames done then). The rate is measured from there on, so
  // that set-up before the first frame (distribution, cost model) does not inflate the estimate.
  std::optional<std::pair<double, std::int64_t>> first;
};

// Frames per second since the first frame's report; nullopt until frames have come after it.
std::optional<double> frames_per_second(const ProgressState& s);
// Seconds left at that rate, known once a point has finished or the rate has been measured over at least a second
// (before that, one slow first frame would make the estimate wrong by orders of magnitude); nullopt before.
std::optional<double> seconds_left(const ProgressState& s);
// "3/64 points  12000/320000 frames  4.1k frames/s  12s elapsed, 1m05s left" (parts not known yet are left out or
// read "left ?").
std::string progress_text(const ProgressState& s);

class ProgressBar {
 public:
  // Draws only when enabled (stderr is a terminal) and once show_after has passed since construction.
  explicit ProgressBar(bool enabled, std::chrono::milliseconds show_after = std::chrono::seconds(2))
      : enabled_(enabled), show_after_(show_after), start_(std::chrono::steady_clock::now()) {}
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar() { finish(); }

  void set_points(std::int64_t total) { state_.points_total = total; }
  void point_done() { ++state_.points_done; }
  // Redraws at most every 100 ms.
  void update(std::int64_t frames_done, std::int64_t frames_total);
  // Clears the bar's line.
  void finish();

 private:
  bool enabled_;
  bool drawn_{false};
  std::chrono::milliseconds show_after_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_{};
  ProgressState state_;
};

}  // namespace brickyard
