#include "core/cost_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace brickyard {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

// A box in coordinates relative to the ray origin, with the parallel-ray test per axis decided once.
struct OriginBox {
  std::array<double, 3> lo, hi;
  std::array<bool, 3> origin_in_slab;  // lo ≤ o < hi: where a ray parallel to that slab lies in it
};

OriginBox relative_to(Vec3 origin, const Box3& box) {
  OriginBox b{};
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = box.lo[a] - origin[a];
    b.hi[a] = box.hi[a] - origin[a];
    b.origin_in_slab[a] = box.lo[a] <= origin[a] && origin[a] < box.hi[a];
  }
  return b;
}

// Per ray: inverse direction components, and which axes the ray is parallel to (1/d not finite).
struct RaySetup {
  std::array<double, 3> inv;
  std::uint32_t parallel;  // bit a: parallel to axis a's slab
};

RaySetup setup_ray(Vec3 dir) {
  RaySetup r{};
  for (int a = 0; a < 3; ++a) {
    const double inv = 1.0 / dir[a];
    if (std::isfinite(inv)) {
      r.inv[a] = inv;
    } else {
      r.parallel |= 1u << a;
    }
  }
  return r;
}

// The slab test shared by intersect_ray_box and the tracers, so they agree bit for bit.
inline bool clip(const OriginBox& b, const RaySetup& r, double& t_enter, double& t_exit) {
  double enter = 0.0;
  double exit = infinity;
  for (int a = 0; a < 3; ++a) {
    if ((r.parallel >> a) & 1u) {
      if (!b.origin_in_slab[a]) return false;
      continue;
    }
    const double t0 = b.lo[a] * r.inv[a];
    const double t1 = b.hi[a] * r.inv[a];
    enter = std::max(enter, std::min(t0, t1));
    exit = std::min(exit, std::max(t0, t1));
  }
  t_enter = enter;
  t_exit = exit;
  return enter < exit;
}

inline std::int64_t lattice_samples(double t_enter, double t_exit, double inv_step) {
  return static_cast<std::int64_t>(std::ceil(t_exit * inv_step) - std::ceil(t_enter * inv_step));
}

void validate(double step, int subsample) {
  if (!(step >= kMinRayStep && step <= kMaxRayStep)) {
    throw std::invalid_argument("cost model: step must be in " + ray_step_range() + " voxels, got " +
                                number_text(step));
  }
  if (subsample < 1) {
    throw std::invalid_argument("cost model: subsample must be >= 1, got " + std::to_string(subsample));
  }
}

void validate(const Box3& box) {
  for (int a = 0; a < 3; ++a) {
    if (!(box.lo[a] <= box.hi[a])) {
      throw std::invalid_argument("cost model: box lo must be <= hi on every axis, got lo " +
                                  std::to_string(box.lo[a]) + " > hi " + std::to_string(box.hi[a]) + " on axis " +
                                  std::to_string(a));
    }
  }
}

bool contains_closed(const Box3& box, Vec3 p) {
  return p.x >= box.lo.x && p.x <= box.hi.x && p.y >= box.lo.y && p.y <= box.hi.y && p.z >= box.lo.z && p.z <= box.hi.z;
}

Vec3 corner(const Box3& box, int c) {
  return {(c & 1) ? box.hi.x : box.lo.x, (c & 2) ? box.hi.y : box.lo.y, (c & 4) ? box.hi.z : box.lo.z};
}

// The box's projection in continuous image coordinates, clipped to [0, W] × [0, H]; see screen_footprint.
struct ImageRect {
  double u0, v0, u1, v1;
  bool empty;
};

ImageRect project_box(const Camera& cam, const Box3& box, double scale) {
  const auto w = static_cast<double>(cam.width);
  const auto h = static_cast<double>(cam.height);
  const ImageRect full{0, 0, w, h, false};
  if (contains_closed(box, cam.eye)) return full;

  // Camera-space coordinates of the corners: x along right, y along up, z (depth) along forward.
  std::array<Vec3, 8> q{};
  for (int c = 0; c < 8; ++c) {
    const Vec3 d = corner(box, c) - cam.eye;
    q[c] = {dot(d, cam.right), dot(d, cam.up), dot(d, cam.forward)};
  }
  double u0 = infinity, v0 = infinity, u1 = -infinity, v1 = -infinity;
  bool any_in_front = false;
  for (const Vec3& p : q) {
    if (!(p.z > 0.0)) continue;
    any_in_front = true;
    const double u = 0.5 * w + p.x / (p.z * scale);
    const double v = 0.5 * h - p.y / (p.z * scale);
    u0 = std::min(u0, u);
    u1 = std::max(u1, u);
    v0 = std::min(v0, v);
    v1 = std::max(v1, v);
  }
  // Every ray has depth > 0 along its length, so a box with no corner in front of the eye plane is never hit.
  if (!any_in_front) return {0, 0, 0, 0, true};

  // Points of the box on the eye plane (z = 0) project to infinity in the image direction (x, −y): corners on
  // the plane, and the crossing points of edges from a corner in front to one on or behind the plane.
  const auto run_off = [&](double x, double y) {
    if (x == 0.0 && y == 0.0) {  // the box touches the eye itself
      u0 = v0 = -infinity;
      u1 = v1 = infinity;
      return;
    }
    if (x > 0.0) u1 = infinity;
    if (x < 0.0) u0 = -infinity;
    if (y > 0.0) v0 = -infinity;
    if (y < 0.0) v1 = infinity;
  };
  for (const Vec3& p : q) {
    if (p.z == 0.0) run_off(p.x, p.y);
  }
  for (int c = 0; c < 8; ++c) {
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (c & bit) continue;  // each edge once: from the corner with the bit clear to the one with it set
      const Vec3 a = q[c];
      const Vec3 b = q[c | bit];
      if ((a.z > 0.0) == (b.z > 0.0) || a.z == 0.0 || b.z == 0.0) continue;
      const double lambda = a.z / (a.z - b.z);
      run_off(a.x + (b.x - a.x) * lambda, a.y + (b.y - a.y) * lambda);
    }
  }
  u0 = std::clamp(u0, 0.0, w);
  u1 = std::clamp(u1, 0.0, w);
  v0 = std::clamp(v0, 0.0, h);
  v1 = std::clamp(v1, 0.0, h);
  return {u0, v0, u1, v1, false};
}

struct BlockRange {
  int i0, i1, j0, j1;
};

BlockRange blocks_near(const ScreenRect& rect, const BlockAxis& bx, const BlockAxis& by) {
  const auto [i0, i1] = bx.near(rect.x0, rect.x1);
  const auto [j0, j1] = by.near(rect.y0, rect.y1);
  return {i0, i1, j0, j1};
}

// Sums over one box's blocks; `ray(i, j)` gives the RaySetup of block (i, j).
template <class RayOf>
RayStats trace_blocks(const OriginBox& box, const BlockRange& r, const BlockAxis& bx, const BlockAxis& by,
                      double inv_step, RayOf&& ray) {
  std::int64_t rays = 0;
  std::int64_t samples = 0;
  for (int j = r.j0; j < r.j1; ++j) {
    std::int64_t row_rays = 0;
    std::int64_t row_samples = 0;
    for (int i = r.i0; i < r.i1; ++i) {
      double t_enter = 0.0;
      double t_exit = 0.0;
      if (!clip(box, ray(i, j), t_enter, t_exit)) continue;
      const std::int64_t w = bx.pixels(i);
      row_rays += w;
      row_samples += w * lattice_samples(t_enter, t_exit, inv_step);
    }
    const std::int64_t h = by.pixels(j);
    rays += h * row_rays;
    samples += h * row_samples;
  }
  return {static_cast<double>(rays), static_cast<double>(samples)};
}

RaySetup block_ray(const Camera& cam, double scale, const BlockAxis& bx, const BlockAxis& by, int i, int j) {
  return setup_ray(normalize(cam.image_dir(bx.centre(i), by.centre(j), scale)));
}

}  // namespace

Box3 to_world(const VoxelBox& b) {
  return {{static_cast<double>(b.lo[0]), static_cast<double>(b.lo[1]), static_cast<double>(b.lo[2])},
          {static_cast<double>(b.hi[0]), static_cast<double>(b.hi[1]), static_cast<double>(b.hi[2])}};
}

bool intersect_ray_box(Vec3 origin, Vec3 dir, const Box3& box, double& t_enter, double& t_exit) {
  return clip(relative_to(origin, box), setup_ray(dir), t_enter, t_exit);
}

ScreenRect screen_footprint(const Camera& cam, const Box3& box) {
  return screen_footprint(cam, box, cam.pixel_scale());
}

ScreenRect screen_footprint(const Camera& cam, const Box3& box, double scale) {
  const ImageRect r = project_box(cam, box, scale);
  if (r.empty) return {};
  const ScreenRect rect{static_cast<int>(std::floor(r.u0)), static_cast<int>(std::floor(r.v0)),
                        static_cast<int>(std::ceil(r.u1)), static_cast<int>(std::ceil(r.v1))};
  return rect.pixels() > 0 ? rect : ScreenRect{};
}

RayStats trace_box(const Camera& cam, const Box3& box, double step, int subsample) {
  validate(step, subsample);
  validate(box);
  const double scale = cam.pixel_scale();
  const ScreenRect rect = screen_footprint(cam, box, scale);
  if (rect.pixels() == 0) return {};
  const BlockAxis bx{subsample, cam.width};
  const BlockAxis by{subsample, cam.height};
  return trace_blocks(relative_to(cam.eye, box), blocks_near(rect, bx, by), bx, by, 1.0 / step,
                      [&](int i, int j) { return block_ray(cam, scale, bx, by, i, j); });
}

void trace_boxes(const Camera& cam, std::span<const Box3> boxes, double step, int subsample, std::span<RayStats> out) {
  validate(step, subsample);
  if (out.size() != boxes.size()) {
    throw std::invalid_argument("trace_boxes: out has " + std::to_string(out.size()) + " entries for " +
                                std::to_string(boxes.size()) + " boxes");
  }
  for (const Box3& box : boxes) validate(box);
  const BlockAxis bx{subsample, cam.width};
  const BlockAxis by{subsample, cam.height};
  const double scale = cam.pixel_scale();
  std::vector<BlockRange> ranges(boxes.size());
  BlockRange all{bx.count(), 0, by.count(), 0};
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    const ScreenRect rect = screen_footprint(cam, boxes[b], scale);
    ranges[b] = rect.pixels() > 0 ? blocks_near(rect, bx, by) : BlockRange{0, 0, 0, 0};
    if (ranges[b].i0 >= ranges[b].i1 || ranges[b].j0 >= ranges[b].j1) continue;
    all = {std::min(all.i0, ranges[b].i0), std::max(all.i1, ranges[b].i1), std::min(all.j0, ranges[b].j0),
           std::max(all.j1, ranges[b].j1)};
  }
  const auto stride = static_cast<std::size_t>(std::max(0, all.i1 - all.i0));
  std::vector<RaySetup> table(stride * static_cast<std::size_t>(std::max(0, all.j1 - all.j0)));
  for (int j = all.j0; j < all.j1; ++j) {
    for (int i = all.i0; i < all.i1; ++i) {
      table[static_cast<std::size_t>(j - all.j0) * stride + static_cast<std::size_t>(i - all.i0)] =
          block_ray(cam, scale, bx, by, i, j);
    }
  }
  const double inv_step = 1.0 / step;
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    out[b] = trace_blocks(relative_to(cam.eye, boxes[b]), ranges[b], bx, by, inv_step, [&](int i, int j) {
      return table[static_cast<std::size_t>(j - all.j0) * stride + static_cast<std::size_t>(i - all.i0)];
    });
  }
}

RayStats estimate_box(const Camera& cam, const Box3& box, double step) {
  validate(step, 1);
  validate(box);
  bool far_field = !contains_closed(box, cam.eye);
  for (int c = 0; c < 8 && far_field; ++c) far_field = dot(corner(box, c) - cam.eye, cam.forward) > 0.0;
  if (!far_field) return trace_box(cam, box, step, std::max(1, std::max(cam.width, cam.height) / 64));

  const double scale = cam.pixel_scale();
  const std::int64_t footprint = screen_footprint(cam, box, scale).pixels();
  if (footprint == 0) return {};
  const Vec3 size = box.hi - box.lo;
  const Vec3 to_centre = (box.lo + box.hi) * 0.5 - cam.eye;
  const double r = length(to_centre);
  const Vec3 w = to_centre * (1.0 / r);
  const double cos_theta = dot(w, cam.forward);
  const double projected_area =
      size.y * size.z * std::abs(w.x) + size.x * size.z * std::abs(w.y) + size.x * size.y * std::abs(w.z);
  const double pixel_solid_angle = scale * scale * cos_theta * cos_theta * cos_theta;
  const double rays = projected_area / (r * r * pixel_solid_angle);
  const double samples = size.x * size.y * size.z / (r * r * pixel_solid_angle * step);
  const auto cap = static_cast<double>(footprint);
  if (rays <= cap) return {rays, samples};
  return {cap, samples * (cap / rays)};
}

}  // namespace brickyard
