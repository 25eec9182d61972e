#pragma once
// Analytic cost model: how many rays and ray samples a job box costs from a camera. Samples lie on one lattice
// per ray shared by all boxes, t_k = k·step from the eye, counted in half-open [t_enter, t_exit) intervals so the
// samples of a partition add up exactly to the samples of the whole.
#include <cstdint>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "core/vec3.hpp"

namespace brickyard {

struct Box3 {
  Vec3 lo, hi;
};
Box3 to_world(const VoxelBox& b);

// Ray–box slab test; zero direction components are handled. Returns false when the ray misses (or touches only
// an edge) and otherwise the entry and exit parameters, t_enter clamped to ≥ 0.
bool intersect_ray_box(Vec3 origin, Vec3 dir, const Box3& box, double& t_enter, double& t_exit);

struct RayStats {
  double rays{0};     // rays that hit the box
  double samples{0};  // lattice samples inside the box
};

// Traces every `subsample`-th pixel in x and y (each standing for subsample² pixels). subsample = 1 is exact for
// the camera's pixel grid.
RayStats trace_box(const Camera& cam, const Box3& box, double step, int subsample = 1);

// A cheap quadrature estimate: projected area of the box in pixels × mean chord / step.
RayStats estimate_box(const Camera& cam, const Box3& box, double step);

// Pixel rectangle [x0,x1)×[y0,y1) covering the box's projection, clipped to the image (empty if behind the eye).
struct ScreenRect {
  int x0{0}, y0{0}, x1{0}, y1{0};
  [[nodiscard]] std::int64_t pixels() const {
    return x1 > x0 && y1 > y0 ? static_cast<std::int64_t>(x1 - x0) * (y1 - y0) : 0;
  }
};
ScreenRect screen_footprint(const Camera& cam, const Box3& box);

// job cost = alpha · samples + beta · rays + gamma (milliseconds when alpha, beta, gamma are in ms).
struct CostCoefficients {
  double alpha{1e-6};  // ms per sample
  double beta{0};      // ms per ray
  double gamma{0};     // ms per job
};
inline double job_cost(const CostCoefficients& c, const RayStats& s) {
  return c.alpha * s.samples + c.beta * s.rays + c.gamma;
}

}  // namespace brickyard
