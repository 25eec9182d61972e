#pragma once
// Procedural volumes, evaluated voxel by voxel by the GPU generator and the CPU versions alike. Double precision,
// only + − × ÷, sqrt and floor (correctly rounded on both sides; sin and cos are our own polynomials, since the
// CUDA and glibc libraries round differently) and the generator kernel is built with -fmad=false, so the GPU and
// CPU give the same bits for every voxel.
#include <cmath>
#include <cstdint>

#include "gpu/hd.hpp"

namespace brickyard::gpu::gen {

inline constexpr double kPi = 3.14159265358979323846;

// sin and cos for |x| ≲ 1e6: reduction by π/2 in two parts (Cody–Waite), then Taylor polynomials on [−π/4, π/4]
// (error below 1e-16 there).
BRICKYARD_HD double sin_poly(double x) {
  const double x2 = x * x;
  return x * (1.0 + x2 * (-1.0 / 6 +
                          x2 * (1.0 / 120 + x2 * (-1.0 / 5040 +
                                                  x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 +
                                                                             x2 * (1.0 / 6227020800.0 +
                                                                                   x2 * (-1.0 / 1307674368000.0))))))));
}
BRICKYARD_HD double cos_poly(double x) {
  const double x2 = x * x;
  return 1.0 +
         x2 * (-0.5 + x2 * (1.0 / 24 +
                            x2 * (-1.0 / 720 +
                                  x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 +
                                                            x2 * (1.0 / 479001600.0 + x2 * (-1.0 / 87178291200.0)))))));
}
BRICKYARD_HD double det_sin(double x, bool cosine = false) {
  constexpr double two_over_pi = 0.63661977236758134308;
  constexpr double pio2_hi = 1.5707963267341256;     // π/2 rounded to 33 bits
  constexpr double pio2_lo = 6.077100506506192e-11;  // π/2 − pio2_hi
  const double kq = floor(x * two_over_pi + 0.5);
  const double r = (x - kq * pio2_hi) - kq * pio2_lo;
  long long q = static_cast<long long>(kq) + (cosine ? 1 : 0);
  q &= 3;
  if (q == 0) return sin_poly(r);
  if (q == 1) return cos_poly(r);
  if (q == 2) return -sin_poly(r);
  return -cos_poly(r);
}
BRICKYARD_HD double det_cos(double x) { return det_sin(x, true); }

// 64-bit integer hash of a lattice point and a seed, mapped to [−1, 1).
BRICKYARD_HD double lattice_value(std::int64_t i, std::int64_t j, std::int64_t k, std::uint64_t seed) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ULL;
  h ^= static_cast<std::uint64_t>(i) * 0xBF58476D1CE4E5B9ULL;
  h = (h ^ (h >> 31)) * 0x94D049BB133111EBULL;
  h ^= static_cast<std::uint64_t>(j) * 0xD6E8FEB86659FD93ULL;
  h = (h ^ (h >> 29)) * 0xBF58476D1CE4E5B9ULL;
  h ^= static_cast<std::uint64_t>(k) * 0xCA5A826395121157ULL;
  h = (h ^ (h >> 32)) * 0x94D049BB133111EBULL;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

BRICKYARD_HD double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// Value noise in [−1, 1] with quintic fade between lattice points.
BRICKYARD_HD double value_noise(double x, double y, double z, std::uint64_t seed) {
  const double fx = floor(x), fy = floor(y), fz = floor(z);
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy), k = static_cast<std::int64_t>(fz);
  const double u = fade(x - fx), v = fade(y - fy), w = fade(z - fz);
  const auto lerp = [](double a, double b, double t) { return a + t * (b - a); };
  const double x00 = lerp(lattice_value(i, j, k, seed), lattice_value(i + 1, j, k, seed), u);
  const double x10 = lerp(lattice_value(i, j + 1, k, seed), lattice_value(i + 1, j + 1, k, seed), u);
  const double x01 = lerp(lattice_value(i, j, k + 1, seed), lattice_value(i + 1, j, k + 1, seed), u);
  const double x11 = lerp(lattice_value(i, j + 1, k + 1, seed), lattice_value(i + 1, j + 1, k + 1, seed), u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

// Fractal Brownian motion: `octaves` octaves of value noise, lacunarity 2, gain 1/2, normalised to about [−1, 1].
BRICKYARD_HD double fbm(double x, double y, double z, std::uint64_t seed, int octaves) {
  double sum = 0, amp = 1, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * value_noise(x, y, z, seed + static_cast<std::uint64_t>(o) * 1013ULL);
    norm += amp;
    amp *= 0.5;
    x *= 2.0;
    y *= 2.0;
    z *= 2.0;
  }
  return sum / norm;
}

BRICKYARD_HD double smoothstep(double e0, double e1, double x) {
  double t = (x - e0) / (e1 - e0);
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  return t * t * (3.0 - 2.0 * t);
}

// Voxel centre of (i, j, k) in normalised coordinates [−1, 1]³ of a volume of n voxels per axis.
BRICKYARD_HD double normalised(std::int64_t i, std::int64_t n) {
  return (2.0 * static_cast<double>(i) + 1.0) / static_cast<double>(n) - 1.0;
}

// A scan-like volume: empty space around an ellipsoidal body whose surface and inner shells ("skin", "bone",
// an inner core) are displaced by fBm noise, with noisy tissue between them. Values in [0, 1].
BRICKYARD_HD double shells(double x, double y, double z, std::uint64_t seed) {
  const double n1 = fbm(2.5 * x + 7.1, 2.5 * y + 3.3, 2.5 * z + 1.7, seed, 5);
  const double ex = x / 0.80, ey = y / 0.70, ez = z / 0.88;
  const double r = sqrt(ex * ex + ey * ey + ez * ez) + 0.07 * n1;
  const double n2 = fbm(6.0 * x, 6.0 * y, 6.0 * z, seed + 77, 4);
  const double w = 0.012;
  const double body = 1.0 - smoothstep(0.95 - w, 0.95 + w, r);
  const double skin = smoothstep(0.88 - w, 0.88 + w, r) * body;
  const double bone = smoothstep(0.55 - w, 0.55 + w, r) * (1.0 - smoothstep(0.63 - w, 0.63 + w, r));
  const double core = 1.0 - smoothstep(0.40 - w, 0.40 + w, r);
  const double tissue = body - skin - bone - core;
  const double v = 0.30 * skin + (0.17 + 0.05 * n2) * tissue + 0.82 * bone + (0.48 + 0.12 * n2) * core;
  return v < 0 ? 0 : (v > 1 ? 1 : v);
}

// Marschner–Lobb test signal (f_M = 6, α = 0.25) on [−1, 1]³, values in [0, 1].
BRICKYARD_HD double marschner_lobb(double x, double y, double z) {
  constexpr double f_m = 6.0, alpha = 0.25;
  const double r = sqrt(x * x + y * y);
  const double rho_r = det_cos(2.0 * kPi * f_m * det_cos(kPi * r / 2.0));
  return (1.0 - det_sin(kPi * z / 2.0) + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha));
}

enum class Kind : std::uint8_t { shells, marschner_lobb };

// Value in [0, 1] of voxel (i, j, k) of a volume of nx × ny × nz voxels.
BRICKYARD_HD double voxel_value(Kind kind, std::uint64_t seed, std::int64_t i, std::int64_t j, std::int64_t k,
                                std::int64_t nx, std::int64_t ny, std::int64_t nz) {
  const double x = normalised(i, nx), y = normalised(j, ny), z = normalised(k, nz);
  return kind == Kind::shells ? shells(x, y, z, seed) : marschner_lobb(x, y, z);
}

// Quantisation as the files and textures store it: unsigned normalised integers round to nearest.
BRICKYARD_HD std::uint16_t to_unorm16(double v) { return static_cast<std::uint16_t>(floor(v * 65535.0 + 0.5)); }
BRICKYARD_HD std::uint8_t to_unorm8(double v) { return static_cast<std::uint8_t>(floor(v * 255.0 + 0.5)); }

}  // namespace brickyard::gpu::gen
