#pragma once
// Our own seeded generator and shuffle: std::shuffle and the standard distributions differ between standard
// libraries, and results must not. xoshiro256** seeded through SplitMix64.
#include <cstdint>
#include <span>
#include <utility>

namespace brickyard {

// SplitMix64: one step of the seed sequence; also a good 64-bit mixer on its own.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  // Independent stream derived from this seed and a stream number (e.g. one per sweep point or per effect).
  static Rng stream(std::uint64_t seed, std::uint64_t stream_id);

  std::uint64_t next_u64();
  // Uniform integer in [0, bound), bound > 0; unbiased (Lemire's multiply-shift with rejection).
  std::uint64_t below(std::uint64_t bound);
  // Uniform double in [0, 1) with 53 random bits.
  double uniform01();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // Standard normal (Box–Muller, our own so it is identical everywhere).
  double normal();

 private:
  std::uint64_t s_[4]{};
};

// Fisher–Yates shuffle with our generator.
template <class T>
void shuffle(std::span<T> items, Rng& rng) {
  for (std::size_t i = items.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng.below(i));
    using std::swap;
    swap(items[i - 1], items[j]);
  }
}

}  // namespace brickyard
