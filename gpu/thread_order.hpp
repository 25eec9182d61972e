#pragma once
// Which pixel of a BX × BY thread block thread t renders (KernelShape in gpu/raycaster.hpp): x fastest, or with
// Morton order the bits of t interleaved (x bit 0, y bit 0, x bit 1, …; the longer edge takes the remaining bits),
// so that every warp and every quad of lanes covers a square where the block allows. Shared with the CPU tests.
#include "gpu/hd.hpp"
#include "gpu/ray_math.hpp"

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

// Line order (RayOrder in gpu/raycaster.hpp): each warp's 32 lanes take 32 consecutive pixels along the "lane axis"
// of the screen (x, or y with along_y), climbing one pixel across it wherever lane·slope passes an integer
// (|slope| ≤ 1), so that a warp follows a screen line of that slope; the kLineWarps warps of a block are parallel
// lines one pixel apart. Block (bx, by), warp w, lane i takes a = 32·bx + i along and
// b = kLineWarps·by + w + f_i − rise across, with f_i = floor(i·slope) − fmin ∈ [0, rise]: for each a,
// (by, w) ↦ b is one to one onto [f_i − rise, ∞) ⊇ [0, ∞), so blocks by ∈ [0, ceil((extent + rise)/kLineWarps))
// cover every pixel once.
inline constexpr int kLineWarps = 8;

struct LineLayout {
  bool along_y{false};
  float slope{0.f};
  int fmin{0};  // min over lanes of floor(i·slope)
  int rise{0};  // max − min of floor(i·slope)
};

BRICKYARD_HD int line_step(int lane, float slope) {
  return static_cast<int>(floor_r(static_cast<float>(lane) * slope));
}

BRICKYARD_HD LineLayout make_line_layout(bool along_y, float slope) {
  LineLayout l{along_y, slope, 0, 0};
  int lo = 0, hi = 0;
  for (int i = 0; i < 32; ++i) {
    const int f = line_step(i, slope);
    lo = f < lo ? f : lo;
    hi = f > hi ? f : hi;
  }
  l.fmin = lo;
  l.rise = hi - lo;
  return l;
}

BRICKYARD_HD void line_pixel(const LineLayout& l, int bx, int by, int thread, int& x, int& y) {
  const int lane = thread & 31, warp = thread >> 5;
  const int a = 32 * bx + lane;
  const int b = kLineWarps * by + warp + (line_step(lane, l.slope) - l.fmin) - l.rise;
  x = l.along_y ? b : a;
  y = l.along_y ? a : b;
}

// Blocks a line-order launch needs for a w × h footprint: along the lane axis and across it.
BRICKYARD_HD void line_blocks(const LineLayout& l, int w, int h, int& blocks_along, int& blocks_across) {
  const int along = l.along_y ? h : w, across = l.along_y ? w : h;
  blocks_along = (along + 31) / 32;
  blocks_across = (across + l.rise + kLineWarps - 1) / kLineWarps;
  blocks_along = blocks_along < 1 ? 1 : blocks_along;
  blocks_across = blocks_across < 1 ? 1 : blocks_across;
}

// The layout whose lanes follow the screen direction of texture axis `axis` at the point c (world): the derivative
// of the pinhole projection (pixel_ray_dir's inverse) along that axis. An axis seen end on gives lanes along x.
template <class R>
BRICKYARD_HD LineLayout axis_line_layout(const RayCamera<R>& cam, V3<R> c, int axis) {
  const V3<R> v = c - cam.eye;
  const V3<R> e{axis == 0 ? R(1) : R(0), axis == 1 ? R(1) : R(0), axis == 2 ? R(1) : R(0)};
  const auto dot = [](V3<R> a, V3<R> b) { return a.x * b.x + a.y * b.y + a.z * b.z; };
  const R z = dot(v, cam.forward), ez = dot(e, cam.forward);
  // d/dε of (v+εe)·right / ((v+εe)·forward), and minus that of up (pixel y grows downwards); the common positive
  // factor 1/(z²·scale) does not change the direction.
  const R dx = dot(e, cam.right) * z - dot(v, cam.right) * ez;
  const R dy = -(dot(e, cam.up) * z - dot(v, cam.up) * ez);
  const R ax = dx < R(0) ? -dx : dx, ay = dy < R(0) ? -dy : dy;
  if (ax >= ay) return make_line_layout(false, ax > R(0) ? static_cast<float>(dy / dx) : 0.f);
  return make_line_layout(true, static_cast<float>(dx / dy));
}

// RayOrder auto's choice for a job centred at c (gpu/raycaster.hpp): lanes along whichever of x and y lies more
// across the ray from the eye to c (x on a tie), stepping through the planes of z, the texture's slices. Returns the
// line axis; the sync axis is always 2.
template <class R>
BRICKYARD_HD int auto_line_axis(V3<R> eye, V3<R> c) {
  const V3<R> d = c - eye;
  const R ax = d.x < R(0) ? -d.x : d.x, ay = d.y < R(0) ? -d.y : d.y;
  return ax <= ay ? 0 : 1;
}
inline constexpr int kAutoSyncAxis = 2;

// Plane synchronisation at the start (RayOrder with a sync axis; gpu/raycaster.cu march_synced): the steps a lane
// waits before its first sample, `lag` ≥ 0 being how far that sample lies beyond the warp's earliest first plane
// along the sync axis and `advance` its step's advance along it; at most kMaxLag (rays nearly parallel to the planes).
inline constexpr int kMaxLag = 512;
BRICKYARD_HD int sync_wait(float lag, float advance) {
  if (!(lag > 0.f)) return 0;
  return lag < static_cast<float>(kMaxLag) * advance ? static_cast<int>(lag / advance + 0.5f) : kMaxLag;
}

// Plane tracking (RayOrder::track; gpu/raycaster.cu march_tracked). Each loop iteration, a lane takes those of its
// next `unroll` samples that lie less than `unroll` of its own steps beyond the warp's front (the nearest next sample
// of any lane, measured along the sync axis), so that the warp's samples of one iteration stay within about a
// step of one plane however the rays diverge; the lane at the front always takes all. A lane that could otherwise
// not finish within the warp's iteration budget takes all too, so a warp never runs longer than its budget.
// `ahead` = (lane's next plane − the front's) ≥ 0, `inv_advance` = 1 / (the lane's advance per step along the axis),
// infinite for a ray parallel to the planes. Returns how many samples the lane takes, 0 … min(unroll, left).
BRICKYARD_HD int track_take(float ahead, float inv_advance, int left, int iterations_left, int unroll) {
  if (left <= 0) return 0;
  int take = unroll;
  if (left <= (iterations_left - 1) * unroll && ahead > 0.f) {
    const float steps = ahead * inv_advance;  // +inf for a parallel ray that is not at the front
    take = steps >= static_cast<float>(unroll) ? 0 : unroll - static_cast<int>(steps);
  }
  return take < left ? take : left;
}

// The way (+1 or −1) a job's rays head along `axis`: that of the ray from the eye to the job's centre c (+1 when it
// runs along the planes). Tracking measures every lane's planes this way and tracks only the lanes that head so.
template <class R>
BRICKYARD_HD float march_sign(V3<R> eye, V3<R> c, int axis) {
  return axis_of(c - eye, axis) < R(0) ? -1.f : 1.f;
}

// A tracking warp's iteration budget: its longest ray's iterations at full pace, plus an eighth and 2 for waiting.
BRICKYARD_HD int track_budget(int longest, int unroll) {
  const int full = (longest + unroll - 1) / unroll;
  return full + full / 8 + 2;
}

}  // namespace brickyard::gpu
