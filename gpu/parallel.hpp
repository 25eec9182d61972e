#pragma once
// Host-side work spread over threads: fn(i) for every i in [0, n), each index exactly once, on up to `threads`
// threads that take the next index as they become free. Callers write results by index, so what they compute does
// not depend on the thread count. The first exception a call throws is rethrown once every thread has stopped.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace brickyard::gpu {

// The machine's cores (std::thread::hardware_concurrency, at least 1).
inline int hardware_threads() { return static_cast<int>(std::max(1U, std::thread::hardware_concurrency())); }

template <class Fn>
void parallel_for(std::int64_t n, int threads, Fn&& fn) {
  const auto count = static_cast<int>(std::clamp<std::int64_t>(n, 0, std::max(threads, 1)));
  if (count <= 1) {
    for (std::int64_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::int64_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&] {
    for (std::int64_t i = next++; i < n && !failed; i = next++) {
      try {
        fn(i);
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(count - 1));
  for (int t = 1; t < count; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace brickyard::gpu
