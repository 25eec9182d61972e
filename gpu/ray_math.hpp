#pragma once
// The raycaster's math, shared bit for bit by the CUDA kernels (Real = float) and the CPU reference (Real = float
// for GPU comparisons, Real = double for exactness tests). It follows core/camera.hpp's pinhole convention and
// core/cost_model.hpp's sample lattice exactly:
//   ray_dir(px, py) = normalize(forward + right·((px + 0.5 − W/2)·s) + up·((H/2 − (py + 0.5))·s)),
//   samples t_k = k·step from the eye, a box with ray interval [t_enter, t_exit) holds k ∈ [ceil(t_enter/step),
//   ceil(t_exit/step)) (computed as t·(1/step)),
// so the samples of bricks and of their split jobs add up to the samples of the whole volume and bricks join
// without seams. The kernels are compiled with -fmad=false, which makes their float arithmetic the same IEEE
// operations as the CPU reference's; the one remaining difference is the texture unit's 8-bit interpolation
// weights (see interpolation_error_bound). The multiply-adds of a sample (its position, the transfer function's
// interpolation, compositing) go through madd_r, which fuses them on both sides when BRICKYARD_FMA is set.
#include <cmath>

#include "gpu/hd.hpp"

namespace brickyard::gpu {

template <class R>
struct V3 {
  R x, y, z;
};
template <class R>
BRICKYARD_HD V3<R> operator+(V3<R> a, V3<R> b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class R>
BRICKYARD_HD V3<R> operator-(V3<R> a, V3<R> b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class R>
BRICKYARD_HD V3<R> operator*(V3<R> a, R s) {
  return {a.x * s, a.y * s, a.z * s};
}
// Component `axis` (0 x, 1 y, 2 z).
template <class R>
BRICKYARD_HD R axis_of(V3<R> v, int axis) {
  return axis == 0 ? v.x : (axis == 1 ? v.y : v.z);
}

template <class R>
struct Rgba {
  R r, g, b, a;
};

// The camera as the kernels need it: eye, forward, right and up (unit), the pixel scale s of core's Camera and the
// image size.
template <class R>
struct RayCamera {
  V3<R> eye, forward, right, up;
  R scale;
  int width, height;
};

// sqrt, floor and ceil: correctly rounded on both sides (device sqrt is IEEE under nvcc's default -prec-sqrt=true).
template <class R>
BRICKYARD_HD R sqrt_r(R v) {
#if defined(__CUDA_ARCH__)
  return sqrt(v);
#else
  return std::sqrt(v);
#endif
}
template <class R>
BRICKYARD_HD R floor_r(R v) {
#if defined(__CUDA_ARCH__)
  return floor(v);
#else
  return std::floor(v);
#endif
}
template <class R>
BRICKYARD_HD R ceil_r(R v) {
#if defined(__CUDA_ARCH__)
  return ceil(v);
#else
  return std::ceil(v);
#endif
}

// Unit direction through the centre of pixel (px, py), in core/camera.hpp's order of operations.
template <class R>
BRICKYARD_HD V3<R> pixel_ray_dir(const RayCamera<R>& cam, int px, int py) {
  const R u = static_cast<R>(px) + R(0.5);
  const R v = static_cast<R>(py) + R(0.5);
  const R half_w = R(0.5) * static_cast<R>(cam.width);
  const R half_h = R(0.5) * static_cast<R>(cam.height);
  const V3<R> d = cam.forward + cam.right * ((u - half_w) * cam.scale) + cam.up * ((half_h - v) * cam.scale);
  const R len = sqrt_r(d.x * d.x + d.y * d.y + d.z * d.z);
  const R inv = R(1) / len;
  return {d.x * inv, d.y * inv, d.z * inv};
}

// a·b + c: under BRICKYARD_FMA (a CMake option, off by default; on an H200 within noise of it, README Speed) one
// fused operation, rounded once, on the GPU (fma) and in the CPU reference (std::fma) alike, so both still do the
// same IEEE operations; otherwise a multiply and an add, as -fmad=false keeps them.
template <class R>
BRICKYARD_HD R madd_r(R a, R b, R c) {
#if defined(BRICKYARD_FMA)
#if defined(__CUDA_ARCH__)
  return fma(a, b, c);
#else
  return std::fma(a, b, c);
#endif
#else
  return a * b + c;
#endif
}

// The point o + d·t, componentwise with madd_r (a sample's position).
template <class R>
BRICKYARD_HD V3<R> ray_point(V3<R> o, V3<R> d, R t) {
  return {madd_r(d.x, t, o.x), madd_r(d.y, t, o.y), madd_r(d.z, t, o.z)};
}

template <class R>
BRICKYARD_HD bool finite_r(R v) {
  return v - v == R(0);  // false for ±inf and NaN; works under -ffast-math-free builds on host and device alike
}

// One axis of the slab test (core/cost_model.hpp intersect_ray_box): a finite 1/d gives t ∈ [(lo − o)/d, (hi − o)/d]
// ordered; otherwise the ray is parallel and lies in the slab iff lo ≤ o < hi (half-open, so a ray inside a shared
// face belongs to exactly one box).
template <class R>
BRICKYARD_HD bool slab(R o, R d, R lo, R hi, R& t_enter, R& t_exit) {
  const R inv = R(1) / d;
  if (!finite_r(inv)) return lo <= o && o < hi;
  const R t0 = (lo - o) * inv;
  const R t1 = (hi - o) * inv;
  const R tn = t0 < t1 ? t0 : t1;
  const R tf = t0 < t1 ? t1 : t0;
  if (tn > t_enter) t_enter = tn;
  if (tf < t_exit) t_exit = tf;
  return true;
}

// Ray–box intersection with t_enter clamped to ≥ 0; a hit needs t_enter < t_exit (an edge or corner touch and a
// box behind the eye are misses).
template <class R>
BRICKYARD_HD bool ray_box(V3<R> o, V3<R> d, V3<R> lo, V3<R> hi, R& t_enter, R& t_exit) {
  t_enter = R(0);
  t_exit = R(3.0e38);
  if (!slab(o.x, d.x, lo.x, hi.x, t_enter, t_exit)) return false;
  if (!slab(o.y, d.y, lo.y, hi.y, t_enter, t_exit)) return false;
  if (!slab(o.z, d.z, lo.z, hi.z, t_enter, t_exit)) return false;
  return t_enter < t_exit;
}

// The lattice indices [k_begin, k_end) of the samples t_k = k·step inside [t_enter, t_exit).
template <class R>
BRICKYARD_HD void lattice_range(R t_enter, R t_exit, R inv_step, int& k_begin, int& k_end) {
  k_begin = static_cast<int>(ceil_r(t_enter * inv_step));
  k_end = static_cast<int>(ceil_r(t_exit * inv_step));
}

// A 1D transfer function: kTfEntries premultiplied RGBA entries (opacity already corrected for the step) over
// values [0, 1], linearly interpolated. Evaluated from shared memory on the GPU, never through the texture unit.
inline constexpr int kTfEntries = 256;

// The interval of a value: x = value·(kTfEntries − 1) clamped to the table, i the entry below it (at most the
// second-to-last), f = x − i the weight of entry i + 1.
template <class R>
BRICKYARD_HD void tf_interval(R value, int& i, R& f) {
  R x = value * R(kTfEntries - 1);
  x = x < R(0) ? R(0) : (x > R(kTfEntries - 1) ? R(kTfEntries - 1) : x);
  i = static_cast<int>(x);
  i = i > kTfEntries - 2 ? kTfEntries - 2 : i;
  f = x - static_cast<R>(i);
}

template <class R, class Entry>
BRICKYARD_HD Rgba<R> tf_lookup(const Entry* table, R value) {
  int i;
  R f;
  tf_interval(value, i, f);
  const Entry a = table[i];
  const Entry b = table[i + 1];
  return {madd_r(f, static_cast<R>(b.x) - static_cast<R>(a.x), static_cast<R>(a.x)),
          madd_r(f, static_cast<R>(b.y) - static_cast<R>(a.y), static_cast<R>(a.y)),
          madd_r(f, static_cast<R>(b.z) - static_cast<R>(a.z), static_cast<R>(a.z)),
          madd_r(f, static_cast<R>(b.w) - static_cast<R>(a.w), static_cast<R>(a.w))};
}

// The same interpolation from kTfEntries pairs, entry i then entry i + 1 − entry i (tf_pairs builds them): a
// multiply-add per channel (madd_r), where tf_lookup also subtracts. With R the entries' own type the result is the
// same bit for bit, since the differences are the same subtractions, made once in advance (a CPU test checks it).
template <class R, class Entry>
BRICKYARD_HD Rgba<R> tf_lookup_pairs(const Entry* pairs, R value) {
  int i;
  R f;
  tf_interval(value, i, f);
  const Entry a = pairs[2 * i];
  const Entry d = pairs[2 * i + 1];
  return {madd_r(f, static_cast<R>(d.x), static_cast<R>(a.x)), madd_r(f, static_cast<R>(d.y), static_cast<R>(a.y)),
          madd_r(f, static_cast<R>(d.z), static_cast<R>(a.z)), madd_r(f, static_cast<R>(d.w), static_cast<R>(a.w))};
}

// Front-to-back accumulation of one premultiplied sample: colour += T·c, T *= 1 − α, with T the transmittance so far
// (under BRICKYARD_FMA T − T·α, fused).
template <class R>
BRICKYARD_HD void composite_sample(Rgba<R>& acc, R& transmittance, const Rgba<R>& s) {
  acc.r = madd_r(transmittance, s.r, acc.r);
  acc.g = madd_r(transmittance, s.g, acc.g);
  acc.b = madd_r(transmittance, s.b, acc.b);
#if defined(BRICKYARD_FMA)
  transmittance = madd_r(-transmittance, s.a, transmittance);
#else
  transmittance = transmittance * (R(1) - s.a);
#endif
}

// Sub-image compositing, front to back: the pixel `front` already holds what lies before `back`.
template <class R>
BRICKYARD_HD void blend_under(Rgba<R>& front, const Rgba<R>& back) {
  const R t = R(1) - front.a;
  front.r = front.r + t * back.r;
  front.g = front.g + t * back.g;
  front.b = front.b + t * back.b;
  front.a = front.a + t * back.a;
}

// Trilinear interpolation with the texture unit's addressing: voxel i's value sits at coordinate i + 0.5, so a
// coordinate u interpolates voxels floor(u − 0.5) and floor(u − 0.5) + 1 with weight frac(u − 0.5). `at(i, j, k)`
// returns the voxel value; the caller guarantees the indices are inside (bricks carry one ghost voxel per side).
template <class R, class At>
BRICKYARD_HD R trilinear(const At& at, R u, R v, R w) {
  const R fu = u - R(0.5), fv = v - R(0.5), fw = w - R(0.5);
  const R bu = floor_r(fu), bv = floor_r(fv), bw = floor_r(fw);
  const int i = static_cast<int>(bu), j = static_cast<int>(bv), k = static_cast<int>(bw);
  const R a = fu - bu, b = fv - bv, c = fw - bw;
  const auto lerp = [](R x, R y, R t) { return x + t * (y - x); };
  const R c00 = lerp(static_cast<R>(at(i, j, k)), static_cast<R>(at(i + 1, j, k)), a);
  const R c10 = lerp(static_cast<R>(at(i, j + 1, k)), static_cast<R>(at(i + 1, j + 1, k)), a);
  const R c01 = lerp(static_cast<R>(at(i, j, k + 1)), static_cast<R>(at(i + 1, j, k + 1)), a);
  const R c11 = lerp(static_cast<R>(at(i, j + 1, k + 1)), static_cast<R>(at(i + 1, j + 1, k + 1)), a);
  return lerp(lerp(c00, c10, b), lerp(c01, c11, b), c);
}

}  // namespace brickyard::gpu
