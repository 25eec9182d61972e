#pragma once
// Pinhole camera and the camera path of Sec. 6. World coordinates are voxel units; the volume occupies
// [0,X]×[0,Y]×[0,Z] (voxel (i,j,k) is the unit cube [i,i+1]×[j,j+1]×[k,k+1]).
#include <cstdint>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/rng.hpp"
#include "core/vec3.hpp"

namespace brickyard {

struct CameraPose {
  Vec3 eye;
  Vec3 focus;
  friend constexpr bool operator==(const CameraPose&, const CameraPose&) = default;
};

// The pinhole convention, shared bit for bit by the cost model, the CPU and the GPU raycasters:
//
//   Image coordinates (u, v) are continuous: u ∈ [0, width] from the left edge, v ∈ [0, height] from the TOP
//   edge. Pixel (px, py) is the square [px, px+1) × [py, py+1); py = 0 is the top row; its centre is
//   (px + 0.5, py + 0.5). Pixels are square: s = pixel_scale() = 2·tan(fov_y/2) / height is the side of a pixel
//   on the image plane at unit distance along `forward`, so the horizontal field of view follows from the aspect.
//
//   image_dir(u, v) = forward + right·((u − width/2)·s) + up·((height/2 − v)·s)      (evaluated in this order)
//   ray_dir(px, py) = normalize(image_dir(px + 0.5, py + 0.5))
//
// so u grows along `right` and v grows along −`up`. The ray starts at `eye`; its parameter t is the distance
// from the eye (unit direction).
struct Camera {
  Vec3 eye;
  Vec3 forward;  // unit, towards the focus
  Vec3 right;    // unit, normalize(forward × world_up)
  Vec3 up;       // unit, right × forward (so right, up, −forward is right-handed)
  double fov_y_deg{45};
  int width{1024};
  int height{1024};

  [[nodiscard]] double pixel_scale() const;
  // Unnormalised direction through the continuous image point (u, v); `scale` = pixel_scale() computed once by
  // a caller that evaluates many rays.
  [[nodiscard]] Vec3 image_dir(double u, double v, double scale) const {
    return forward + right * ((u - 0.5 * width) * scale) + up * ((0.5 * height - v) * scale);
  }
  [[nodiscard]] Vec3 image_dir(double u, double v) const { return image_dir(u, v, pixel_scale()); }
  // Unit direction of the ray through the centre of pixel (px, py), i.e. through (px + 0.5, py + 0.5).
  [[nodiscard]] Vec3 ray_dir(double px, double py) const { return normalize(image_dir(px + 0.5, py + 0.5)); }
};

// forward = normalize(focus − eye); world up is +z unless |forward·z| > 0.99, then +y; right = normalize(forward
// × world up); up = right × forward. Throws std::invalid_argument for eye == focus, fov_y_deg outside (0, 180)
// or an image dimension < 1.
Camera make_camera(const CameraPose& pose, double fov_y_deg, int width, int height);

// The camera path of Sec. 6, with diag = |(X, Y, Z)| and centre = (X, Y, Z)/2:
//   eye:   outside the closed volume box and at most max_distance·diag from the centre;
//   focus: inside the closed volume box;
//   each step of eye and of focus is at most max_step·diag long.
//
// Defaults and why. The paper says only "a certain distance" and "a fraction of the diagonal".
//   max_distance = 1.0: the eye ranges from touching a face (0.5·X from the centre for a cube) to one diagonal
//     away, where a 1024³ volume (bounding sphere radius diag/2) still spans ±30° and fills a 30° view: the range
//     from "inside the data, a few bricks on screen" to "the whole volume on screen", as in the paper's Fig. 6.
//     Farther away every brick is cheap and the balancing problem disappears.
//   max_step = 0.03 (about 53 voxels for 1024³). Two demands of Sec. 6 pull against each other: the path must
//     "eventually sample all possible areas" for the Table 1 averages to mean anything, and the previous frame must
//     predict the next "within a few percent" (Fig. 8, whole-frame totals). Measured with the cost model (1024³,
//     1024², 30°, whole-volume samples over the first 400 frames; eye octants visited in 5000 frames; seeds 1–4):
//       max_step  median change  95th pct  eye octants
//       0.01      0.7%           2.2%      1–4
//       0.02      1.5–2.5%       6–8%      4–5
//       0.03      2.7–5.1%       10–14%    4–8
//       0.05      3.4–6.0%       16–23%    7–8
//     The walk is about as diffusive as a self-avoiding walk, so coverage grows slowly with the step. 0.03 keeps the
//     median change within a few percent and lets the eye reach most of the shell; the paper itself says its path is
//     less coherent than a typical session. (Reproduce: tests/core/camera_test.cpp, the two CameraPath tests on
//     coverage and coherence.)
struct CameraPathParams {
  Extent3 volume{1024, 1024, 1024};
  int frames{5000};
  std::uint64_t seed{1};
  int candidates{5};
  double max_distance{1.0};  // eye within max_distance × diagonal of the volume centre; must be > 0.5
  double max_step{0.03};     // each step at most max_step × diagonal; > 0
};

// Farthest-point random walk. Frame 0: focus at the volume centre, eye uniform in its allowed region (rejection
// sampling). Every later frame, for the eye and independently for the focus: draw `candidates` random steps
// (random_step), drop those whose new position violates the constraints, and take the one whose new position
// lies farthest from the nearest earlier position of that point (the first candidate on a tie); when none is
// valid draw a new set, and throw std::invalid_argument after 1000 empty sets. Nearest distances are exact
// (a uniform grid of cell 2·max_step·diag finds them: the current position is always within one step). The eye
// and the focus draw from their own streams, Rng::stream(seed, 0) and Rng::stream(seed, 1). Deterministic in the
// seed. Throws std::invalid_argument naming the value for frames < 1, candidates < 1, max_step ≤ 0,
// max_distance ≤ 0.5 (no room outside the box), max_distance / max_step > 1e9, or a volume dimension < 1.
std::vector<CameraPose> camera_path(const CameraPathParams& params);

// The building blocks of camera_path, exposed so tests can re-simulate the walk independently.
enum class PathPoint { eye, focus };
[[nodiscard]] Rng path_rng(const CameraPathParams& params, PathPoint point);
// Direction uniform on the sphere (a normalised Gaussian triple), length uniform in (0, max_length].
[[nodiscard]] Vec3 random_step(Rng& rng, double max_length);
[[nodiscard]] bool position_allowed(const CameraPathParams& params, PathPoint point, Vec3 p);
// Frame 0's eye: uniform in the allowed region, drawn from the eye's stream.
[[nodiscard]] Vec3 initial_eye(const CameraPathParams& params, Rng& rng);

}  // namespace brickyard
