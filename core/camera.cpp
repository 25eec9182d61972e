#include "core/camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/number_text.hpp"

namespace brickyard {

double Camera::pixel_scale() const {
  return 2.0 * std::tan(0.5 * fov_y_deg * std::numbers::pi / 180.0) / static_cast<double>(height);
}

Camera make_camera(const CameraPose& pose, double fov_y_deg, int width, int height) {
  if (!(fov_y_deg > 0.0 && fov_y_deg < 180.0)) {
    throw std::invalid_argument("make_camera: fov_y_deg must be in (0, 180), got " + number_text(fov_y_deg));
  }
  if (width < 1 || height < 1) {
    throw std::invalid_argument("make_camera: image size must be at least 1x1, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  const Vec3 view = pose.focus - pose.eye;
  if (!(length(view) > 0.0)) {
    throw std::invalid_argument("make_camera: eye and focus coincide at (" + number_text(pose.eye.x) + ", " +
                                number_text(pose.eye.y) + ", " + number_text(pose.eye.z) + ")");
  }
  Camera cam;
  cam.eye = pose.eye;
  cam.forward = normalize(view);
  const Vec3 world_up = std::abs(cam.forward.z) > 0.99 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
  cam.right = normalize(cross(cam.forward, world_up));
  cam.up = cross(cam.right, cam.forward);
  cam.fov_y_deg = fov_y_deg;
  cam.width = width;
  cam.height = height;
  return cam;
}

namespace {

// A new candidate set is drawn when a whole set violates the constraints; this many in a row means the
// constraints leave (next to) no room to move.
constexpr int max_empty_candidate_sets = 1000;

Vec3 volume_size(Extent3 v) { return {static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z)}; }

void validate(const CameraPathParams& p) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("camera_path: " + what); };
  if (p.volume.x < 1 || p.volume.y < 1 || p.volume.z < 1) {
    fail("volume dimensions must be >= 1, got " + std::to_string(p.volume.x) + "x" + std::to_string(p.volume.y) + "x" +
         std::to_string(p.volume.z));
  }
  if (p.frames < 1) fail("frames must be >= 1, got " + std::to_string(p.frames));
  if (p.candidates < 1) fail("candidates must be >= 1, got " + std::to_string(p.candidates));
  if (!(p.max_step > 0.0) || !std::isfinite(p.max_step)) {
    fail("max_step must be a finite value > 0, got " + number_text(p.max_step));
  }
  // Above half the diagonal the ball around the centre contains the whole box, so the eye's region is one
  // connected shell; below, it falls apart into caps over the faces and the walk could never leave the first.
  if (!(p.max_distance > 0.5) || !std::isfinite(p.max_distance)) {
    fail(
        "max_distance must be a finite value > 0.5 (half the diagonal: the eye must fit outside the volume all "
        "around it), got " +
        number_text(p.max_distance));
  }
  if (p.max_distance / p.max_step > 1e9) {
    fail("max_distance / max_step must be <= 1e9 (more steps than that to cross the region is no walk), got " +
         number_text(p.max_distance) + " / " + number_text(p.max_step));
  }
}

// Exact nearest-neighbour queries over a growing point set: a uniform grid hashed by cell, one linked list of
// points per cell. With cell side c, the cell coordinates of two points less than c apart per axis differ by at
// most 1 (rounding moves x/c by ~1e-16 relative, and validate() keeps |x/c| below ~1e9), so every point within
// c/2 of a query lies in the 3×3×3 cells around it. A query is therefore exact when some inserted point lies within
// c/2 of it: the walk uses c = 2·step and always has its current position within one step of a candidate.
class NearestGrid {
 public:
  NearestGrid(double cell, std::size_t capacity) : inv_cell_(1.0 / cell) {
    std::size_t slots = 16;
    while (slots < 2 * capacity) slots *= 2;
    slots_.resize(slots);
    mask_ = slots - 1;
    points_.reserve(capacity);
    next_.reserve(capacity);
  }

  // The caller inserts at most `capacity` points, so the table stays at most half full.
  void insert(Vec3 p) {
    const Key key = key_of(p);
    Slot& slot = slots_[find(key)];
    if (slot.head < 0) slot.key = key;
    next_.push_back(slot.head);
    slot.head = static_cast<std::int32_t>(points_.size());
    points_.push_back(p);
  }

  // Squared distance to the nearest inserted point; requires one within cell/2 of q (see above).
  [[nodiscard]] double nearest_sq(Vec3 q) const {
    const Key k = key_of(q);
    double best = std::numeric_limits<double>::infinity();
    for (std::int64_t dz = -1; dz <= 1; ++dz) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const Slot& slot = slots_[find({k.x + dx, k.y + dy, k.z + dz})];
          for (std::int32_t i = slot.head; i >= 0; i = next_[static_cast<std::size_t>(i)]) {
            const Vec3 d = points_[static_cast<std::size_t>(i)] - q;
            best = std::min(best, dot(d, d));
          }
        }
      }
    }
    return best;
  }

 private:
  struct Key {
    std::int64_t x{0}, y{0}, z{0};
    friend constexpr bool operator==(Key, Key) = default;
  };
  struct Slot {
    Key key;
    std::int32_t head{-1};  // first point of the cell's list; -1: empty slot
  };

  [[nodiscard]] Key key_of(Vec3 p) const {
    return {static_cast<std::int64_t>(std::floor(p.x * inv_cell_)),
            static_cast<std::int64_t>(std::floor(p.y * inv_cell_)),
            static_cast<std::int64_t>(std::floor(p.z * inv_cell_))};
  }
  // The slot holding `key`, or the empty slot where it would go (linear probing).
  [[nodiscard]] std::size_t find(Key key) const {
    std::uint64_t h = static_cast<std::uint64_t>(key.x) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(key.y) * 0xC2B2AE3D27D4EB4FULL;
    h ^= static_cast<std::uint64_t>(key.z) * 0x165667B19E3779F9ULL;
    h ^= h >> 29;
    for (std::size_t i = static_cast<std::size_t>(h) & mask_;; i = (i + 1) & mask_) {
      if (slots_[i].head < 0 || slots_[i].key == key) return i;
    }
  }

  double inv_cell_;
  std::vector<Slot> slots_;
  std::size_t mask_{0};
  std::vector<Vec3> points_;
  std::vector<std::int32_t> next_;
};

// One point's walk: frame 0 at `start`, then farthest-point steps (see camera_path).
std::vector<Vec3> walk(const CameraPathParams& params, PathPoint point, Vec3 start, Rng& rng) {
  const double max_length = params.max_step * length(volume_size(params.volume));
  const auto frames = static_cast<std::size_t>(params.frames);
  std::vector<Vec3> positions;
  positions.reserve(frames);
  positions.push_back(start);
  NearestGrid earlier(2.0 * max_length, frames);
  earlier.insert(start);
  while (positions.size() < frames) {
    const Vec3 current = positions.back();
    double best_sq = -1.0;
    Vec3 best;
    for (int set = 0; set < max_empty_candidate_sets && best_sq < 0.0; ++set) {
      for (int c = 0; c < params.candidates; ++c) {
        const Vec3 p = current + random_step(rng, max_length);
        if (!position_allowed(params, point, p)) continue;
        const double d_sq = earlier.nearest_sq(p);
        if (d_sq > best_sq) {
          best_sq = d_sq;
          best = p;
        }
      }
    }
    if (best_sq < 0.0) {
      throw std::invalid_argument(std::string("camera_path: no valid ") + (point == PathPoint::eye ? "eye" : "focus") +
                                  " step in " + std::to_string(max_empty_candidate_sets) + " candidate sets at frame " +
                                  std::to_string(positions.size()) + " (max_step " + number_text(params.max_step) +
                                  ", max_distance " + number_text(params.max_distance) + ", candidates " +
                                  std::to_string(params.candidates) + "): the constraints leave no room to move");
    }
    positions.push_back(best);
    earlier.insert(best);
  }
  return positions;
}

}  // namespace

Rng path_rng(const CameraPathParams& params, PathPoint point) {
  return Rng::stream(params.seed, point == PathPoint::eye ? 0 : 1);
}

Vec3 random_step(Rng& rng, double max_length) {
  Vec3 dir;
  double len = 0.0;
  while (!(len > 0.0)) {
    dir = {rng.normal(), rng.normal(), rng.normal()};
    len = length(dir);
  }
  return dir * (max_length * (1.0 - rng.uniform01()) / len);
}

bool position_allowed(const CameraPathParams& params, PathPoint point, Vec3 p) {
  const Vec3 size = volume_size(params.volume);
  const bool inside = p.x >= 0 && p.x <= size.x && p.y >= 0 && p.y <= size.y && p.z >= 0 && p.z <= size.z;
  if (point == PathPoint::focus) return inside;
  const Vec3 from_centre = p - size * 0.5;
  const double r = params.max_distance * length(size);
  return !inside && dot(from_centre, from_centre) <= r * r;
}

Vec3 initial_eye(const CameraPathParams& params, Rng& rng) {
  // Rejection from the cube around the ball. With max_distance > 0.5 the ball has at least 2.7× the box's volume
  // (diag³ ≥ 3√3·XYZ), so the shell is ≥ 63% of the ball and ≥ 33% of the cube: the loop ends quickly.
  const Vec3 size = volume_size(params.volume);
  const Vec3 centre = size * 0.5;
  const double r = params.max_distance * length(size);
  for (;;) {
    const Vec3 p = centre + Vec3{rng.uniform(-r, r), rng.uniform(-r, r), rng.uniform(-r, r)};
    if (position_allowed(params, PathPoint::eye, p)) return p;
  }
}

std::vector<CameraPose> camera_path(const CameraPathParams& params) {
  validate(params);
  Rng eye_rng = path_rng(params, PathPoint::eye);
  Rng focus_rng = path_rng(params, PathPoint::focus);
  const Vec3 first_eye = initial_eye(params, eye_rng);
  const std::vector<Vec3> eyes = walk(params, PathPoint::eye, first_eye, eye_rng);
  const std::vector<Vec3> foci = walk(params, PathPoint::focus, volume_size(params.volume) * 0.5, focus_rng);
  std::vector<CameraPose> path(eyes.size());
  for (std::size_t i = 0; i < path.size(); ++i) path[i] = {eyes[i], foci[i]};
  return path;
}

}  // namespace brickyard
