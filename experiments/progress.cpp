#include "experiments/progress.hpp"

#include <cstdio>
#include <string>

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
}  // namespace

void ProgressBar::update(std::int64_t done, std::int64_t total) {
  if (!enabled_ || total <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && done < total && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  drawn_ = true;
  const double fraction = static_cast<double>(done) / static_cast<double>(total);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  constexpr int width = 30;
  const int filled = static_cast<int>(fraction * width);
  const std::string bar =
      std::string(static_cast<std::size_t>(filled), '#') + std::string(static_cast<std::size_t>(width - filled), '.');
  const std::string eta = done > 0 ? duration_text(elapsed * (1 - fraction) / fraction) : std::string("?");
  std::fprintf(stderr, "\r[%s] %3.0f%%  %lld/%lld frames  %s elapsed, ETA %s\033[K", bar.c_str(), 100 * fraction,
               static_cast<long long>(done), static_cast<long long>(total), duration_text(elapsed).c_str(),
               eta.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (!drawn_) return;
  std::fputs("\r\033[K", stderr);
  std::fflush(stderr);
  drawn_ = false;
}

}  // namespace brickyard
