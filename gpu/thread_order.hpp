#pragma once
// Which pixel of a BX × BY thread block thread t renders (KernelShape in gpu/raycaster.hpp): x fastest, or with
// Morton order the bits of t interleaved (x bit 0, y bit 0, x bit 1, …; the longer edge takes the remaining bits),
// so that every warp and every quad of lanes covers a square where the block allows. Shared with the CPU tests.
#include "gpu/hd.hpp"

namespace brickyard::gpu {

constexpr int log2_exact(int v) { return v <= 1 ? 0 : 1 + log2_exact(v / 2); }

template <int BX, int BY, bool Morton>
BRICKYARD_HD void thread_pixel(int t, int& x, int& y) {
  if constexpr (!Morton) {
    x = t % BX;
    y = t / BX;
  } else {
    constexpr int kLx = log2_exact(BX), kLy = log2_exact(BY);
    static_assert((1 << kLx) == BX && (1 << kLy) == BY, "Morton order needs power-of-two block edges");
    x = 0;
    y = 0;
    int bit = 0;
    for (int i = 0; i < (kLx > kLy ? kLx : kLy); ++i) {
      if (i < kLx) x |= ((t >> bit++) & 1) << i;
      if (i < kLy) y |= ((t >> bit++) & 1) << i;
    }
  }
}

}  // namespace brickyard::gpu
