#pragma once
// Analytic cost model: how many rays and ray samples a job box costs from a camera (the pinhole convention of
// core/camera.hpp). job cost = α·samples + β·rays + γ.
//
// Samples lie on one lattice per ray shared by all boxes: t_k = k·step, k = 0, 1, …, with t the distance from
// the eye. A box whose ray interval is [t_enter, t_exit) holds the samples with t_enter ≤ t_k < t_exit:
//   count = ceil(t_exit·(1/step)) − ceil(t_enter·(1/step)).
// The slab planes of boxes that share a face give bit-identical t, and the intervals are half-open, so for
// subsample = 1 the samples of boxes that partition a box add up EXACTLY to the samples of the whole box.
#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/number_text.hpp"
#include "core/vec3.hpp"

namespace brickyard {

// The ray step (voxels) every part of brickyard accepts: from 1000 samples per voxel to one per 1000 voxels. Outside
// it the sample counts stop meaning anything (a step of 1e-300 overflows them).
inline constexpr double kMinRayStep = 1e-3;
inline constexpr double kMaxRayStep = 1e3;
// "[0.001, 1000]", for the messages that refuse a step outside it.
inline std::string ray_step_range() {
  std::string text = "[";  // appended, not "[" + …: GCC 12 warns falsely (-Wrestrict) on that once inlined
  text += number_text(kMinRayStep);
  text += ", ";
  text += number_text(kMaxRayStep);
  text += "]";
  return text;
}

struct Box3 {
  Vec3 lo, hi;
};
// The world box of integer voxels [lo, hi): voxel i spans [i, i+1], so the box is [lo, hi] in world units.
Box3 to_world(const VoxelBox& b);

// Ray–box slab test, with t in units of |dir| from `origin`. Per axis with direction component d:
//   1/d finite:      the slab gives t ∈ [(lo − o)·(1/d), (hi − o)·(1/d)] (ordered);
//   1/d not finite:  (d = ±0, or subnormal) the ray is parallel to the slab and lies in it iff lo ≤ o < hi —
//                    half-open, so a ray inside a face shared by two boxes belongs to exactly one of them.
// t_enter = max(0, entries), t_exit = min(exits); a hit needs t_enter < t_exit, so a ray that touches only an
// edge or a corner (zero length inside) is a miss, and so is a box behind the origin. No NaN arises.
bool intersect_ray_box(Vec3 origin, Vec3 dir, const Box3& box, double& t_enter, double& t_exit);

struct RayStats {
  double rays{0};     // pixels whose ray hits the box (each traced ray counts for the pixels it stands for)
  double samples{0};  // lattice samples inside the box, weighted likewise
  // Samples of the job's longest ray: its critical path on a GPU, where a small job cannot fill the chip and waits
  // for its longest ray. 0 where not counted (trace_box, estimate_box and the ray-counted model leave it 0).
  double longest{0};
  friend constexpr bool operator==(const RayStats&, const RayStats&) = default;
};

// Traces one ray per block of subsample × subsample pixels: blocks tile the image from the top-left corner, the
// ray goes through the block's centre (s·i + s/2 for full blocks) and stands for the block's pixels (s², less
// for the partial blocks at the right and bottom edges when the image size is not a multiple of s). subsample = 1
// traces every pixel centre, exactly ray_dir(px, py). Only blocks near the box's screen footprint are traced; that
// never changes the result. Throws std::invalid_argument for step ≤ 0, subsample < 1 or a box with lo > hi.
RayStats trace_box(const Camera& cam, const Box3& box, double step, int subsample = 1);

// Blocks of s pixels along one image axis of n pixels, as trace_box tiles the image: block i covers
// [s·i, min(s·i + s, n)), and the ray through its centre stands for its pixels.
struct BlockAxis {
  int s, n;
  [[nodiscard]] int count() const { return (n + s - 1) / s; }
  [[nodiscard]] double centre(int i) const { return 0.5 * static_cast<double>(s * i + std::min(s * i + s, n)); }
  [[nodiscard]] std::int64_t pixels(int i) const { return std::min(s * i + s, n) - s * i; }
  // Blocks overlapping the pixel range [p0 − 1, p1 + 1): a block whose centre ray hits the box has its centre,
  // and so part of its pixels, within the footprint (plus far more margin than rounding needs).
  [[nodiscard]] std::array<int, 2> near(int p0, int p1) const {
    return {std::max(0, (p0 - 1) / s), std::min(count(), (p1 + 1 + s - 1) / s)};
  }
};

// trace_box for many boxes from one camera: every ray is set up once (32 bytes per ray inside the union of the
// boxes' footprints, allocated once per call) and reused for every box. out[i] = trace_box(cam, boxes[i], step,
// subsample) bit for bit. Throws std::invalid_argument as trace_box, or when out.size() != boxes.size().
void trace_boxes(const Camera& cam, std::span<const Box3> boxes, double step, int subsample, std::span<RayStats> out);

// A cheap O(1) quadrature estimate for a box in front of the camera. Seen from distance r (eye to box centre,
// unit direction w, θ the angle between w and forward) the box covers the solid angle A⊥/r², where
// A⊥ = Sy·Sz·|w_x| + Sx·Sz·|w_y| + Sx·Sy·|w_z| is its area projected along w, and one pixel covers
// pixel_scale²·cos³θ, so
//   rays    ≈ A⊥ / (r² · pixel_scale² · cos³θ)
//   samples ≈ rays × mean chord / step,   mean chord = V / A⊥ (Cauchy: the chords over A⊥ integrate to V),
// i.e. samples ≈ V / (r² · pixel_scale² · cos³θ · step). This is the far-field limit: the error grows as
// (box size / r)². Measured against trace_box (subsample 1, 1024², 30°, 200 random boxes of 16–128 voxels
// on screen): samples within 0.5% median, 1.6% worst at r = 5 box diagonals; 0.1% / 0.6% at 10 diagonals;
// 1.5% / 15% at 3 diagonals. A box partly off screen has its rays capped at its screen_footprint's pixels (samples
// scaled alike); one entirely off screen costs nothing. A box that contains the eye or reaches behind the eye
// plane has no far field: it falls back to trace_box with about 64 rays across the image.
RayStats estimate_box(const Camera& cam, const Box3& box, double step);

// Pixel rectangle [x0,x1)×[y0,y1) covering the box's projection, clipped to the image. It contains every pixel
// whose centre ray hits the box: the bounding rectangle of the projected corners, rounded outwards. A box that
// reaches behind the eye is clipped exactly at the eye plane: where an edge crosses that plane the projection
// runs off to infinity in the crossing point's image direction, and the rectangle extends to the image border
// there. A box containing the eye covers the whole image; one entirely behind it is empty ({0,0,0,0}).
struct ScreenRect {
  int x0{0}, y0{0}, x1{0}, y1{0};
  [[nodiscard]] std::int64_t pixels() const {
    return x1 > x0 && y1 > y0 ? static_cast<std::int64_t>(x1 - x0) * (y1 - y0) : 0;
  }
  friend constexpr bool operator==(const ScreenRect&, const ScreenRect&) = default;
};
ScreenRect screen_footprint(const Camera& cam, const Box3& box);
// The same with `scale` = cam.pixel_scale() computed once by a caller that projects many boxes from one camera (it
// costs a tan()): bit for bit the result above when scale is that value.
ScreenRect screen_footprint(const Camera& cam, const Box3& box, double scale);

// job cost = alpha · samples + beta · rays + gamma + delta · longest (milliseconds when the coefficients are in ms).
struct CostCoefficients {
  double alpha{1e-6};  // ms per sample
  double beta{0};      // ms per ray
  double gamma{0};     // ms per job
  double delta{0};     // ms per sample of the job's longest ray
};
inline double job_cost(const CostCoefficients& c, const RayStats& s) {
  return c.alpha * s.samples + c.beta * s.rays + c.gamma + c.delta * s.longest;
}

}  // namespace brickyard
