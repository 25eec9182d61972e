#include "core/camera.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/cost_model.hpp"

namespace brickyard {
namespace {

constexpr double pi = std::numbers::pi;

double angle_deg(Vec3 a, Vec3 b) { return std::acos(dot(normalize(a), normalize(b))) * 180.0 / pi; }

void expect_orthonormal_right_handed(const Camera& c) {
  EXPECT_NEAR(length(c.forward), 1.0, 1e-12);
  EXPECT_NEAR(length(c.right), 1.0, 1e-12);
  EXPECT_NEAR(length(c.up), 1.0, 1e-12);
  EXPECT_NEAR(dot(c.forward, c.right), 0.0, 1e-12);
  EXPECT_NEAR(dot(c.forward, c.up), 0.0, 1e-12);
  EXPECT_NEAR(dot(c.right, c.up), 0.0, 1e-12);
  // right × up = −forward: (right, up, −forward) is right-handed, as in OpenGL's view space.
  const Vec3 back = cross(c.right, c.up);
  EXPECT_NEAR(distance(back, c.forward * -1.0), 0.0, 1e-12);
}

TEST(Camera, LooksAtTheFocusWithWorldZUpAndAnOrthonormalBasis) {
  const Camera c = make_camera({{-100, 20, 30}, {50, 60, 70}}, 30, 640, 480);
  EXPECT_NEAR(distance(c.forward, normalize(Vec3{150, 40, 40})), 0.0, 1e-12);
  expect_orthonormal_right_handed(c);
  EXPECT_GT(c.up.z, 0.0);              // world up is +z
  EXPECT_NEAR(c.right.z, 0.0, 1e-12);  // right is horizontal
}

TEST(Camera, LooksAlongPlusXWithRightAlongMinusYAndUpAlongZ) {
  const Camera c = make_camera({{0, 0, 0}, {10, 0, 0}}, 45, 100, 100);
  EXPECT_EQ(c.forward, (Vec3{1, 0, 0}));
  EXPECT_EQ(c.right, (Vec3{0, -1, 0}));
  EXPECT_EQ(c.up, (Vec3{0, 0, 1}));
}

TEST(Camera, UsesYAsWorldUpWhenLookingAlmostStraightUpOrDown) {
  for (const double sign : {1.0, -1.0}) {
    const Camera c = make_camera({{0, 0, 0}, {0.1, 0, sign * 10}}, 45, 64, 64);
    expect_orthonormal_right_handed(c);
    EXPECT_GT(std::abs(c.forward.z), 0.99);
    EXPECT_NEAR(c.right.y, 0.0, 1e-12);  // right ⟂ world up +y
    EXPECT_GT(c.up.y, 0.0);
  }
}

TEST(Camera, CentrePixelOfAnOddImageLooksAlongForward) {
  const Camera c = make_camera({{1, 2, 3}, {40, -7, 12}}, 40, 101, 51);
  EXPECT_NEAR(distance(c.ray_dir(50, 25), c.forward), 0.0, 1e-15);
}

TEST(Camera, TopRowLooksUpAndLeftColumnLooksLeft) {
  const Camera c = make_camera({{0, 0, 0}, {10, 0, 0}}, 45, 200, 100);
  EXPECT_GT(dot(c.ray_dir(100, 0), c.up), 0.0);
  EXPECT_LT(dot(c.ray_dir(100, 99), c.up), 0.0);
  EXPECT_LT(dot(c.ray_dir(0, 50), c.right), 0.0);
  EXPECT_GT(dot(c.ray_dir(199, 50), c.right), 0.0);
}

TEST(Camera, ImageEdgesSpanTheVerticalFieldOfViewAndPixelsAreSquare) {
  const Camera c = make_camera({{0, 0, 0}, {0, 10, 0}}, 50, 300, 100);
  // The top and bottom image edges at the centre column are fov/2 from forward.
  EXPECT_NEAR(angle_deg(c.image_dir(150, 0), c.forward), 25.0, 1e-10);
  EXPECT_NEAR(angle_deg(c.image_dir(150, 100), c.forward), 25.0, 1e-10);
  // Horizontal half-extent on the image plane is aspect × vertical half-extent: tan(h/2) = 3·tan(25°).
  EXPECT_NEAR(angle_deg(c.image_dir(300, 50), c.forward), std::atan(3 * std::tan(25 * pi / 180)) * 180 / pi, 1e-10);
  // Neighbouring pixel centres are equally far apart horizontally and vertically on the image plane.
  const Vec3 a = c.image_dir(150.5, 50.5), b = c.image_dir(151.5, 50.5), d = c.image_dir(150.5, 51.5);
  EXPECT_NEAR(distance(a, b), distance(a, d), 1e-15);
  EXPECT_NEAR(distance(a, b), 2 * std::tan(25 * pi / 180) / 100, 1e-15);
}

TEST(Camera, RayDirIsTheUnitImageDirThroughThePixelCentre) {
  const Camera c = make_camera({{5, -300, 40}, {30, 30, 30}}, 30, 64, 48);
  for (const auto& [px, py] : std::array<std::array<int, 2>, 3>{{{0, 0}, {63, 47}, {17, 30}}}) {
    const Vec3 d = c.ray_dir(px, py);
    EXPECT_NEAR(length(d), 1.0, 1e-15);
    EXPECT_NEAR(distance(d, normalize(c.image_dir(px + 0.5, py + 0.5))), 0.0, 0.0);
  }
}

void expect_invalid(auto&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning " << needle;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Camera, RejectsDegenerateParameters) {
  expect_invalid([] { (void)make_camera({{1, 1, 1}, {1, 1, 1}}, 30, 10, 10); }, "coincide");
  expect_invalid([] { (void)make_camera({{0, 0, 0}, {1, 1, 1}}, 0, 10, 10); }, "fov_y_deg");
  expect_invalid([] { (void)make_camera({{0, 0, 0}, {1, 1, 1}}, 180, 10, 10); }, "got 180");
  expect_invalid([] { (void)make_camera({{0, 0, 0}, {1, 1, 1}}, 30, 0, 10); }, "0x10");
}

// ---------------------------------------------------------------------------------------------------------------
// Camera path

Vec3 size_of(Extent3 v) { return {double(v.x), double(v.y), double(v.z)}; }

bool inside_closed(Vec3 p, Vec3 size) {
  return p.x >= 0 && p.y >= 0 && p.z >= 0 && p.x <= size.x && p.y <= size.y && p.z <= size.z;
}

struct PathCase {
  const char* name;
  CameraPathParams params;
};

class CameraPathTest : public ::testing::TestWithParam<PathCase> {};

TEST_P(CameraPathTest, EveryPoseRespectsEveryConstraint) {
  const CameraPathParams& p = GetParam().params;
  const auto path = camera_path(p);
  ASSERT_EQ(path.size(), static_cast<std::size_t>(p.frames));
  const Vec3 size = size_of(p.volume);
  const Vec3 centre = size * 0.5;
  const double diag = length(size);
  EXPECT_EQ(path[0].focus, centre);
  for (std::size_t f = 0; f < path.size(); ++f) {
    SCOPED_TRACE(f);
    EXPECT_FALSE(inside_closed(path[f].eye, size));
    EXPECT_LE(distance(path[f].eye, centre), p.max_distance * diag);
    EXPECT_TRUE(inside_closed(path[f].focus, size));
    if (f == 0) continue;
    // The step vector was scaled to at most max_step·diag; adding it to the position rounds by an ulp or so.
    EXPECT_LE(distance(path[f].eye, path[f - 1].eye), p.max_step * diag * (1 + 1e-12));
    EXPECT_LE(distance(path[f].focus, path[f - 1].focus), p.max_step * diag * (1 + 1e-12));
    EXPECT_GT(distance(path[f].eye, path[f - 1].eye), 0.0);
  }
}

double nearest_sq_brute_force(const std::vector<Vec3>& points, Vec3 q) {
  double best = INFINITY;
  for (const Vec3& p : points) best = std::min(best, dot(p - q, p - q));
  return best;
}

// An independent re-simulation of one point's walk with an O(n²) nearest-earlier-position scan; it shares only
// the candidate generator and the constraint predicate with the implementation.
std::vector<Vec3> brute_force_walk(const CameraPathParams& p, PathPoint point, Vec3 start, Rng& rng) {
  const double max_length = p.max_step * length(size_of(p.volume));
  std::vector<Vec3> pos{start};
  while (pos.size() < static_cast<std::size_t>(p.frames)) {
    std::vector<Vec3> valid;
    while (valid.empty()) {
      for (int c = 0; c < p.candidates; ++c) {
        const Vec3 q = pos.back() + random_step(rng, max_length);
        if (position_allowed(p, point, q)) valid.push_back(q);
      }
    }
    std::size_t best = 0;
    for (std::size_t c = 1; c < valid.size(); ++c) {
      if (nearest_sq_brute_force(pos, valid[c]) > nearest_sq_brute_force(pos, valid[best])) best = c;
    }
    pos.push_back(valid[best]);
  }
  return pos;
}

TEST_P(CameraPathTest, EachStepIsTheValidCandidateFarthestFromItsNearestEarlierPosition) {
  const CameraPathParams& p = GetParam().params;
  const auto path = camera_path(p);
  Rng eye_rng = path_rng(p, PathPoint::eye);
  Rng focus_rng = path_rng(p, PathPoint::focus);
  const Vec3 first_eye = initial_eye(p, eye_rng);
  const auto eyes = brute_force_walk(p, PathPoint::eye, first_eye, eye_rng);
  const auto foci = brute_force_walk(p, PathPoint::focus, size_of(p.volume) * 0.5, focus_rng);
  for (std::size_t f = 0; f < path.size(); ++f) {
    ASSERT_EQ(path[f].eye, eyes[f]) << "frame " << f;
    ASSERT_EQ(path[f].focus, foci[f]) << "frame " << f;
  }
}

TEST_P(CameraPathTest, TheSameSeedGivesTheSamePathAndAnotherSeedADifferentOne) {
  CameraPathParams p = GetParam().params;
  const auto a = camera_path(p);
  EXPECT_EQ(a, camera_path(p));
  p.seed += 1;
  const auto b = camera_path(p);
  EXPECT_NE(a.front().eye, b.front().eye);
  EXPECT_NE(a.back().eye, b.back().eye);
  EXPECT_NE(a.back().focus, b.back().focus);
}

INSTANTIATE_TEST_SUITE_P(
    Volumes, CameraPathTest,
    ::testing::Values(
        PathCase{"Cube", {.volume = {64, 64, 64}, .frames = 400, .seed = 3}},
        PathCase{"FlatBoxThreeCandidatesLongSteps",
                 {.volume = {200, 100, 12},
                  .frames = 300,
                  .seed = 9,
                  .candidates = 3,
                  .max_distance = 0.6,
                  .max_step = 0.05}},
        PathCase{
            "OneCandidateHugeSteps",
            {.volume = {30, 40, 50}, .frames = 200, .seed = 5, .candidates = 1, .max_distance = 3.0, .max_step = 0.7}},
        PathCase{"ManyCandidates", {.volume = {1024, 1024, 1024}, .frames = 300, .seed = 11, .candidates = 12}}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

// Octant of p around c as a number 0..7.
int octant(Vec3 p, Vec3 c) { return (p.x > c.x) + 2 * (p.y > c.y) + 4 * (p.z > c.z); }

TEST(CameraPath, WithLongEnoughStepsThePathVisitsEveryOctantAroundTheVolumeWithEyeAndFocus) {
  // The walk is diffusive: the default max_step = 0.03 lets the eye reach 4–8 of the octants of its shell in 5000
  // frames, depending on the seed (camera.hpp gives the table); 0.1 sweeps around the whole volume for any seed.
  const CameraPathParams p{.max_step = 0.1};  // 1024³, 5000 frames
  const auto path = camera_path(p);
  const Vec3 centre = size_of(p.volume) * 0.5;
  std::set<int> eye_octants, focus_octants;
  for (const auto& pose : path) {
    eye_octants.insert(octant(pose.eye, centre));
    focus_octants.insert(octant(pose.focus, centre));
  }
  EXPECT_EQ(eye_octants.size(), 8u);
  EXPECT_EQ(focus_octants.size(), 8u);
}

TEST(CameraPath, TheDefaultStepsChangeTheVolumesCostByAFewPercentPerFrameAtMost) {
  // The reason for the default max_step (Fig. 8 of the paper): previous-frame costs predict the next frame.
  CameraPathParams p;
  p.frames = 300;
  const auto path = camera_path(p);
  const Box3 volume{{0, 0, 0}, {1024, 1024, 1024}};
  std::vector<double> change;
  double previous = 0;
  for (const auto& pose : path) {
    const double samples = trace_box(make_camera(pose, 30, 1024, 1024), volume, 1.0, 16).samples;
    if (previous > 0) change.push_back(std::abs(samples / previous - 1));
    previous = samples;
  }
  std::sort(change.begin(), change.end());
  // Measured for seed 1 (camera.hpp's table): median 2.7%, 95th percentile 9.5%.
  EXPECT_LT(change[change.size() / 2], 0.05);
  EXPECT_LT(change[change.size() * 95 / 100], 0.15);
}

TEST(CameraPath, FarthestPointSamplingCoversMoreGroundThanAPlainRandomWalk) {
  // With one candidate the walk is a plain random walk that keeps crossing its own track; with five it moves on
  // to fresh ground. Count the distinct cells of two steps' side the focus visits (seeds 1–10 give 2.2–2.9×).
  CameraPathParams p{.volume = {256, 256, 256}, .frames = 1000, .seed = 1};
  const double cell = 2 * p.max_step * length(size_of(p.volume));
  const auto cells_visited = [cell](const std::vector<CameraPose>& path) {
    std::set<std::array<double, 3>> cells;
    for (const auto& pose : path) {
      cells.insert({std::floor(pose.focus.x / cell), std::floor(pose.focus.y / cell), std::floor(pose.focus.z / cell)});
    }
    return static_cast<double>(cells.size());
  };
  const double five = cells_visited(camera_path(p));
  p.candidates = 1;
  const double one = cells_visited(camera_path(p));
  EXPECT_GT(five, 1.8 * one);
}

TEST(CameraPath, StepDirectionsAreUniformAndLengthsUniformUpToTheMaximum) {
  Rng rng(17);
  const int n = 60000;
  Vec3 mean{};
  std::array<int, 8> oct{};
  double mean_length = 0, max_length = 0, min_length = INFINITY;
  for (int i = 0; i < n; ++i) {
    const Vec3 s = random_step(rng, 2.0);
    mean = mean + normalize(s) * (1.0 / n);
    ++oct[static_cast<std::size_t>(octant(s, {}))];
    mean_length += length(s) / n;
    max_length = std::max(max_length, length(s));
    min_length = std::min(min_length, length(s));
  }
  EXPECT_LT(length(mean), 0.02);
  for (const int c : oct) EXPECT_NEAR(c, n / 8, 5 * std::sqrt(n / 8.0));
  EXPECT_NEAR(mean_length, 1.0, 0.01);
  EXPECT_LE(max_length, 2.0 * (1 + 1e-15));
  EXPECT_GT(min_length, 0.0);
}

TEST(CameraPath, RejectsParametersThatAdmitNoWalkNamingTheValue) {
  const auto with = [](auto change) {
    CameraPathParams p{.volume = {32, 32, 32}, .frames = 10};
    change(p);
    return [p] { (void)camera_path(p); };
  };
  expect_invalid(with([](auto& p) { p.frames = 0; }), "frames must be >= 1, got 0");
  expect_invalid(with([](auto& p) { p.candidates = -2; }), "candidates must be >= 1, got -2");
  expect_invalid(with([](auto& p) { p.max_step = 0; }), "max_step");
  expect_invalid(with([](auto& p) { p.max_step = NAN; }), "max_step");
  expect_invalid(with([](auto& p) { p.max_distance = 0.5; }), "got 0.5");
  expect_invalid(with([](auto& p) { p.max_distance = 0.4; }), "max_distance");
  expect_invalid(with([](auto& p) { p.max_step = 1e-10; }), "max_distance / max_step");
  expect_invalid(with([](auto& p) { p.volume = {32, 0, 32}; }), "32x0x32");
}

TEST(CameraPath, ThrowsWhenNoCandidateSetHasAValidStep) {
  // A focus inside a 1×1 needle a million voxels long, with steps up to 10⁶ voxels: practically every step
  // leaves the needle sideways (about one in 10⁶ does not).
  const CameraPathParams p{.volume = {1, 1, 1000000}, .frames = 3, .max_step = 1.0};
  expect_invalid([&] { (void)camera_path(p); }, "no valid focus step in 1000 candidate sets");
}

}  // namespace
}  // namespace brickyard
