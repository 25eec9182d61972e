#include "experiments/progress.hpp"

#include <cstdio>

namespace brickyard {

namespace {

std::string duration_text(double s) {
  char buffer[32];
  if (s < 60) {
    std::snprintf(buffer, sizeof buffer, "%.0fs", s);
  } else if (s < 3600) {
    std::snprintf(buffer, sizeof buffer, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%dh%02dm", static_cast<int>(s) / 3600, static_cast<int>(s) / 60 % 60);
  }
  return buffer;
}

std::string rate_text(double per_s) {
  char buffer[32];
  if (per_s >= 1e6) {
    std::snprintf(buffer, sizeof buffer, "%.1fM", per_s / 1e6);
  } else if (per_s >= 1e4) {
    std::snprintf(buffer, sizeof buffer, "%.0fk", per_s / 1e3);
  } else if (per_s >= 1e3) {
    std::snprintf(buffer, sizeof buffer, "%.1fk", per_s / 1e3);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.3g", per_s);
  }
  return buffer;
}

}  // namespace

std::optional<double> frames_per_second(const ProgressState& s) {
  if (!s.first) return std::nullopt;
  const double seconds = s.elapsed_s - s.first->first;
  const std::int64_t frames = s.frames_done - s.first->second;
  if (frames <= 0 || seconds <= 0) return std::nullopt;
  return static_cast<double>(frames) / seconds;
}

std::optional<double> seconds_left(const ProgressState& s) {
  const std::optional<double> rate = frames_per_second(s);
  if (!rate) return std::nullopt;
  if (s.points_done == 0 && s.elapsed_s - s.first->first < 1.0) return std::nullopt;
  return static_cast<double>(s.frames_total - s.frames_done) / *rate;
}

std::string progress_text(const ProgressState& s) {
  std::string text;
  if (s.points_total > 0) {
    text += std::to_string(s.points_done) + "/" + std::to_string(s.points_total) + " points  ";
  }
  text += std::to_string(s.frames_done) + "/" + std::to_string(s.frames_total) + " frames  ";
  if (const auto rate = frames_per_second(s)) text += rate_text(*rate) + " frames/s  ";
  text += duration_text(s.elapsed_s) + " elapsed, ";
  const std::optional<double> left = seconds_left(s);
  text += left ? duration_text(*left) + " left" : std::string("left ?");
  return text;
}

void ProgressBar::update(std::int64_t frames_done, std::int64_t frames_total) {
  if (!enabled_ || frames_total <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  state_.elapsed_s = std::chrono::duration<double>(now - start_).count();
  state_.frames_done = frames_done;
  state_.frames_total = frames_total;
  if (!state_.first && frames_done > 0) state_.first = std::make_pair(state_.elapsed_s, frames_done);
  if (now - start_ < show_after_) return;
  if (drawn_ && frames_done < frames_total && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  drawn_ = true;
  constexpr int width = 24;
  const double fraction = static_cast<double>(frames_done) / static_cast<double>(frames_total);
  const int filled = static_cast<int>(fraction * width);
  const std::string bar =
      std::string(static_cast<std::size_t>(filled), '#') + std::string(static_cast<std::size_t>(width - filled), '.');
  std::fprintf(stderr, "\r[%s] %3.0f%%  %s\033[K", bar.c_str(), 100 * fraction, progress_text(state_).c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (!drawn_) return;
  std::fputs("\r\033[K", stderr);
  std::fflush(stderr);
  drawn_ = false;
}

}  // namespace brickyard
