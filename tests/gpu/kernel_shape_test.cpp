// The job kernels' thread shapes: names, and that every shape's thread order covers its block exactly once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.hpp"
#include "core/rng.hpp"
#include "gpu/raycaster.hpp"
#include "gpu/render.hpp"
#include "gpu/thread_order.hpp"

namespace brickyard::gpu {
namespace {

TEST(KernelShape, EveryCompiledShapeIsNamedAndParsedBack) {
  EXPECT_EQ(to_string(kKernelShapes[0]), "8x16");
  EXPECT_EQ(to_string(KernelShape{16, 16, true}), "16x16-morton");
  for (const KernelShape& s : kKernelShapes) EXPECT_EQ(parse_kernel_shape(to_string(s)), s);
}

TEST(KernelShape, AnUnknownNameIsRefusedListingTheCompiledOnes) {
  try {
    parse_kernel_shape("7x7");
    FAIL() << "7x7 accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("expected one of 8x16, 8x16-morton, ", 0), 0u) << m;
    EXPECT_NE(m.find(", got '7x7'"), std::string::npos) << m;
  }
  EXPECT_THROW(parse_kernel_shape("8x16 "), std::invalid_argument);
  EXPECT_THROW(parse_kernel_shape(""), std::invalid_argument);
}

TEST(KernelShape, BlocksAreWholeWarpsWithinTheHardwareLimit) {
  for (const KernelShape& s : kKernelShapes) {
    const int threads = s.block_x * s.block_y;
    EXPECT_EQ(threads % 32, 0) << to_string(s);
    EXPECT_LE(threads, 1024) << to_string(s);
  }
}

template <int BX, int BY, bool Morton>
void expect_bijection() {
  std::set<std::pair<int, int>> seen;
  for (int t = 0; t < BX * BY; ++t) {
    int x = -1, y = -1;
    thread_pixel<BX, BY, Morton>(t, x, y);
    ASSERT_TRUE(x >= 0 && x < BX && y >= 0 && y < BY) << BX << "x" << BY << " thread " << t;
    seen.insert({x, y});
  }
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(BX * BY)) << BX << "x" << BY << (Morton ? "-morton" : "");
}

TEST(ThreadPixel, EveryShapeCoversItsBlockOnce) {
  expect_bijection<8, 16, false>();
  expect_bijection<8, 16, true>();
  expect_bijection<16, 8, false>();
  expect_bijection<32, 4, false>();
  expect_bijection<4, 32, false>();
  expect_bijection<16, 16, true>();
  expect_bijection<8, 8, true>();
  expect_bijection<32, 8, false>();
  expect_bijection<32, 32, true>();
}

TEST(ThreadPixel, MortonOrderGivesEveryWarpASquareOrTwoWhereTheBlockAllows) {
  // 8 × 8: lanes 0–31 interleave x and y bits: x in [0, 8), y in [0, 4); quads are 2 × 2.
  for (int warp = 0; warp < 2; ++warp) {
    int x0 = 99, x1 = -1, y0 = 99, y1 = -1;
    for (int lane = 0; lane < 32; ++lane) {
      int x, y;
      thread_pixel<8, 8, true>(warp * 32 + lane, x, y);
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      if (lane % 4 == 0) {
        int qx, qy;
        thread_pixel<8, 8, true>(warp * 32 + lane + 3, qx, qy);
        EXPECT_EQ(qx, x + 1);
        EXPECT_EQ(qy, y + 1);
      }
    }
    EXPECT_EQ(x1 - x0 + 1, 8);
    EXPECT_EQ(y1 - y0 + 1, 4);
    EXPECT_EQ(y0, 4 * warp);
  }
  int x, y;
  thread_pixel<8, 16, false>(13, x, y);  // x fastest: thread 13 of an 8-wide block is (5, 1)
  EXPECT_EQ(x, 5);
  EXPECT_EQ(y, 1);
}

TEST(RayOrder, IsNamedForItsAxes) {
  EXPECT_EQ(to_string(RayOrder{}), "tiles");
  EXPECT_EQ(to_string(RayOrder{-1, 2}), "tiles-sync-z");
  EXPECT_EQ(parse_ray_order("tiles-sync-x"), (RayOrder{-1, 0}));
  EXPECT_EQ(to_string(RayOrder{1, -1}), "line-y");
  EXPECT_EQ(to_string(RayOrder{2, 0}), "line-z-sync-x");
  EXPECT_EQ(to_string(RayOrder{0, 2, true}), "line-x-track-z");
  EXPECT_EQ(to_string(RayOrder{kAutoLine, -1}), "auto");
  EXPECT_EQ(to_string(RayOrder{kAutoLine, -1, true}), "auto-track");
  EXPECT_EQ(parse_ray_order("auto"), (RayOrder{kAutoLine, -1}));
  EXPECT_EQ(parse_ray_order("auto-track"), (RayOrder{kAutoLine, -1, true}));
  EXPECT_EQ(parse_ray_order("line-y-track-z"), (RayOrder{1, 2, true}));
  int named = 0;
  for (int line = -1; line < 3; ++line) {
    for (int sync = -1; sync < 3; ++sync) {
      for (const bool track : {false, true}) {
        if (line < 0 ? track : sync == line || (track && sync < 0)) continue;
        const RayOrder o{line, sync, track};
        EXPECT_EQ(parse_ray_order(to_string(o)), o) << to_string(o);
        ++named;
      }
    }
  }
  EXPECT_EQ(named, 1 + 3 + 3 * (1 + 2 + 2));  // tiles, 3 tiles syncs; per line axis: alone, 2 syncs, 2 tracks
  EXPECT_THROW(parse_ray_order("line-w"), std::invalid_argument);
  EXPECT_THROW(parse_ray_order("line-x-sync-x"), std::invalid_argument);
  EXPECT_THROW(parse_ray_order("line-x-track-x"), std::invalid_argument);
  EXPECT_THROW(parse_ray_order("line-x-track"), std::invalid_argument);
  EXPECT_THROW(parse_ray_order("tiles-track"), std::invalid_argument);
  EXPECT_THROW(parse_ray_order("tiles-track-z"), std::invalid_argument);
  EXPECT_THROW(parse_ray_order("tiles-sync-w"), std::invalid_argument);
  EXPECT_THROW(parse_ray_order("line-x-sync-"), std::invalid_argument);
  EXPECT_THROW(parse_ray_order("Tiles"), std::invalid_argument);
  EXPECT_THROW(parse_ray_order(""), std::invalid_argument);
}

TEST(RayOrder, OnlyTilesAutoAndLinesWithAnotherSyncAxisAreAccepted) {
  EXPECT_NO_THROW(check_ray_order({}));
  for (int sync = 0; sync < 3; ++sync) {
    EXPECT_NO_THROW(check_ray_order({-1, sync})) << sync;                            // tiles may sync on any axis
    EXPECT_THROW(check_ray_order({-1, sync, true}), std::invalid_argument) << sync;  // but do not track
  }
  EXPECT_NO_THROW(check_ray_order({kAutoLine, -1}));
  for (int line = 0; line < 3; ++line) {
    for (int sync = -1; sync < 3; ++sync) {
      if (sync == line) {
        EXPECT_THROW(check_ray_order({line, sync}), std::invalid_argument) << line;
      } else {
        EXPECT_NO_THROW(check_ray_order({line, sync})) << line << " " << sync;
      }
    }
  }
  for (int line = 0; line < 3; ++line) {
    for (int sync = 0; sync < 3; ++sync) {
      if (sync != line) {
        EXPECT_NO_THROW(check_ray_order({line, sync, true})) << line << " " << sync;
      }
    }
    EXPECT_THROW(check_ray_order({line, -1, true}), std::invalid_argument) << line;  // tracking needs a sync axis
    EXPECT_THROW(check_ray_order({line, line, true}), std::invalid_argument) << line;
  }
  EXPECT_NO_THROW(check_ray_order({kAutoLine, -1, true}));
  EXPECT_THROW(check_ray_order({-1, -1, true}), std::invalid_argument);  // tiles do not track
  EXPECT_THROW(check_ray_order({kAutoLine, 2}), std::invalid_argument);  // auto chooses its own
  EXPECT_THROW(check_ray_order({4, -1}), std::invalid_argument);
  EXPECT_THROW(check_ray_order({-2, -1}), std::invalid_argument);
  EXPECT_THROW(check_ray_order({0, 3}), std::invalid_argument);
  try {
    check_ray_order({0, 0});
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line axis 0, sync axis 0"), std::string::npos) << e.what();
  }
}

TEST(LinePixel, EveryLayoutCoversTheFootprintOnceWithTheBlocksItAsksFor) {
  for (const bool along_y : {false, true}) {
    for (const float slope : {0.f, 0.3f, -0.7f, 1.f, -1.f, 0.999f, 0.0625f}) {
      const LineLayout l = make_line_layout(along_y, slope);
      for (const auto& [w, h] : {std::pair{53, 37}, std::pair{1, 1}, std::pair{64, 8}, std::pair{5, 300}}) {
        int bx_n = 0, by_n = 0;
        line_blocks(l, w, h, bx_n, by_n);
        std::vector<int> hits(static_cast<std::size_t>(w) * h, 0);
        for (int bx = 0; bx < bx_n; ++bx) {
          for (int by = 0; by < by_n; ++by) {
            for (int t = 0; t < 32 * kLineWarps; ++t) {
              int x, y;
              line_pixel(l, bx, by, t, x, y);
              if (x >= 0 && x < w && y >= 0 && y < h) ++hits[static_cast<std::size_t>(y) * w + x];
            }
          }
        }
        for (std::size_t i = 0; i < hits.size(); ++i) {
          ASSERT_EQ(hits[i], 1) << "along_y " << along_y << " slope " << slope << " " << w << "x" << h << " pixel "
                                << i;
        }
      }
    }
  }
}

TEST(LinePixel, AWarpFollowsItsSlopeOnePixelPerLaneAlong) {
  const LineLayout l = make_line_layout(false, 0.25f);
  for (int lane = 1; lane < 32; ++lane) {
    int x0, y0, x1, y1;
    line_pixel(l, 2, 3, lane - 1, x0, y0);
    line_pixel(l, 2, 3, lane, x1, y1);
    EXPECT_EQ(x1, x0 + 1);
    EXPECT_EQ(y1 - y0, lane % 4 == 0 ? 1 : 0) << lane;  // floor(lane / 4) climbs every fourth lane
  }
}

TEST(AutoRayOrder, ChoosesTheOrdersTheReadmeReportsForTheSpeedBenchmarksViews) {
  // brickyard_gpu_speed's views of a 1024^3 volume from 2·1024 away along each direction (README, Speed): auto
  // takes lanes along the one of x and y more across the ray, synchronised on z.
  const V3<double> c{512, 512, 512};
  const auto from = [&](double x, double y, double z) {
    const double n = std::sqrt(x * x + y * y + z * z);
    return V3<double>{c.x + 2048 * x / n, c.y + 2048 * y / n, c.z + 2048 * z / n};
  };
  EXPECT_EQ(auto_line_axis(from(1.0, 0.8, 0.6), c), 1);  // oblique: line-y-sync-z
  EXPECT_EQ(auto_line_axis(from(-1, -1, -1), c), 0);     // diagonal, a tie: line-x-sync-z
  EXPECT_EQ(auto_line_axis(from(0, 0, -1), c), 0);       // along z, a tie: line-x-sync-z
  EXPECT_EQ(auto_line_axis(from(-1, 0, 0), c), 1);       // along x: line-y-sync-z
  EXPECT_EQ(auto_line_axis(from(0.2, -0.9, 0.1), c), 0);
  EXPECT_EQ(kAutoSyncAxis, 2);
}

TEST(AxisLineLayout, FollowsTheProjectedTextureAxis) {
  // Independently: project the point and the point moved a little along the axis with the pinhole convention of
  // core/camera.hpp, and compare the screen direction with the layout's.
  const Camera cam = make_camera({{900, 700, 500}, {100, 120, 140}}, 30.0, 1024, 1024);
  const RayCamera<double> rc = to_ray_camera<double>(cam);
  const Vec3 c{150, 90, 200};
  const auto project = [&](Vec3 p, double& u, double& v) {
    const Vec3 d = p - cam.eye;
    const double z = dot(d, cam.forward);
    u = 0.5 * cam.width + dot(d, cam.right) / (z * cam.pixel_scale());
    v = 0.5 * cam.height - dot(d, cam.up) / (z * cam.pixel_scale());
  };
  for (int axis = 0; axis < 3; ++axis) {
    const Vec3 e{axis == 0 ? 1e-3 : 0, axis == 1 ? 1e-3 : 0, axis == 2 ? 1e-3 : 0};
    double u0, v0, u1, v1;
    project(c, u0, v0);
    project(c + e, u1, v1);
    const double du = u1 - u0, dv = v1 - v0;
    const LineLayout l = axis_line_layout(rc, V3<double>{c.x, c.y, c.z}, axis);
    EXPECT_EQ(l.along_y, std::abs(dv) > std::abs(du)) << axis;
    EXPECT_NEAR(l.slope, l.along_y ? du / dv : dv / du, 1e-4) << axis;
    EXPECT_LE(std::abs(l.slope), 1.f);
  }
  // An axis seen end on: lanes along x, no slope.
  const Camera down = make_camera({{50, 50, 400}, {50, 50, 0}}, 30.0, 64, 64);
  const LineLayout end_on = axis_line_layout(to_ray_camera<double>(down), V3<double>{50, 50, 20}, 2);
  EXPECT_FALSE(end_on.along_y);
  EXPECT_EQ(end_on.slope, 0.f);
}

// A warp of lanes under plane tracking, a replay of gpu/raycaster.cu march_tracked's loop for lanes that head the
// job's way (the others take `unroll` samples every iteration): lane i's next sample lies on plane
// u0[i] + s·advance[i] after s samples; it has n[i] samples. It tests the rule, track_take and track_budget, which the
// kernel shares; the kernel's own loop is tested on the GPU (gpu_test.cpp, every ray order bit for bit).
struct TrackedWarp {
  std::vector<float> u0, advance;
  std::vector<int> n;
};
struct TrackRun {
  int iterations{0};
  int budget{0};
  std::vector<int> taken;                    // per lane, samples taken in all
  std::vector<std::vector<int>> first_take;  // per iteration, per lane: index of the first sample taken, or −1
  std::vector<std::vector<int>> count;       // per iteration, per lane: samples taken
  std::vector<int> forced;                   // per lane: iterations it took more than ahead-of-front allowed
};
TrackRun run_tracking(const TrackedWarp& w, int unroll) {
  const std::size_t lanes = w.n.size();
  TrackRun r;
  r.taken.assign(lanes, 0);
  r.forced.assign(lanes, 0);
  r.budget = track_budget(*std::max_element(w.n.begin(), w.n.end()), unroll);
  for (int it = 0; it < 1000000; ++it) {
    std::vector<float> u(lanes, std::numeric_limits<float>::infinity());
    float front = std::numeric_limits<float>::infinity();
    for (std::size_t i = 0; i < lanes; ++i) {
      if (r.taken[i] < w.n[i]) u[i] = w.u0[i] + static_cast<float>(r.taken[i]) * w.advance[i];
      front = std::min(front, u[i]);
    }
    if (std::isinf(front)) break;
    r.first_take.emplace_back(lanes, -1);
    r.count.emplace_back(lanes, 0);
    for (std::size_t i = 0; i < lanes; ++i) {
      if (std::isinf(u[i])) continue;
      const float inv = w.advance[i] > 0 ? 1.f / w.advance[i] : std::numeric_limits<float>::infinity();
      const int left = w.n[i] - r.taken[i];
      const int c = track_take(u[i] - front, inv, left, r.budget - it, unroll);
      // Without the budget: the samples within `unroll` of the lane's own steps of the front.
      const int free =
          u[i] == front
              ? unroll
              : (w.advance[i] > 0 ? std::max(0, unroll - static_cast<int>((u[i] - front) / w.advance[i])) : 0);
      if (c > std::min(free, left)) ++r.forced[i];
      if (c > 0) r.first_take.back()[i] = r.taken[i];
      r.count.back()[i] = c;
      r.taken[i] += c;
    }
    ++r.iterations;
  }
  return r;
}

TEST(PlaneTracking, MeasuresPlanesTheWayTheJobsRaysHead) {
  const V3<double> eye{10, 50, 90}, c{40, 50, 20};
  EXPECT_EQ(march_sign(eye, c, 0), 1.f);   // x grows from the eye to the centre
  EXPECT_EQ(march_sign(eye, c, 1), 1.f);   // along the planes of y: +1
  EXPECT_EQ(march_sign(eye, c, 2), -1.f);  // z falls
}

TEST(PlaneTracking, EveryLaneTakesAllItsSamplesInOrderWithinTheWarpsBudget) {
  Rng rng(7);
  for (const int unroll : {1, 2, 4, 8}) {
    for (int trial = 0; trial < 200; ++trial) {
      TrackedWarp w;
      for (int i = 0; i < 32; ++i) {
        const double kind = rng.uniform01();
        // Mostly rays of one direction entering at different planes; some parallel to the planes (advance 0), some
        // empty, some that start far behind or end early.
        w.u0.push_back(static_cast<float>(200 * rng.uniform01()));
        w.advance.push_back(kind < 0.1 ? 0.f : static_cast<float>(0.05 + 0.9 * rng.uniform01()));
        w.n.push_back(kind > 0.95 ? 0 : 1 + static_cast<int>(600 * rng.uniform01()));
      }
      const TrackRun r = run_tracking(w, unroll);
      ASSERT_LE(r.iterations, r.budget) << "unroll " << unroll << " trial " << trial;
      for (int i = 0; i < 32; ++i) {
        ASSERT_EQ(r.taken[static_cast<std::size_t>(i)], w.n[static_cast<std::size_t>(i)]) << "lane " << i;
      }
      for (const auto& c : r.count) {
        for (const int k : c) ASSERT_TRUE(k >= 0 && k <= unroll);
      }
    }
  }
}

TEST(PlaneTracking, KeepsDivergingRaysOnOnePlaneWhereAStartInStepDriftsApart) {
  // 32 rays whose advance per step along the axis spreads by 10% (a warp's perspective spread over a long march),
  // all starting on plane 0 and crossing 400 planes: tracking keeps every iteration's samples within `unroll` steps
  // of the front; marching each lane at full pace from a common start spreads them over 36 planes by the end.
  for (const int unroll : {1, 4}) {
    TrackedWarp w;
    for (int i = 0; i < 32; ++i) {
      w.u0.push_back(0.f);
      w.advance.push_back(0.40f + 0.04f * static_cast<float>(i) / 31.f);
      w.n.push_back(static_cast<int>(400 / w.advance.back()));
    }
    const TrackRun r = run_tracking(w, unroll);
    float worst = 0;
    for (std::size_t it = 0; it < r.first_take.size(); ++it) {
      float lo = 1e30f, hi = -1e30f;
      for (std::size_t i = 0; i < 32; ++i) {
        if (r.first_take[it][i] < 0) continue;
        const float first = w.u0[i] + static_cast<float>(r.first_take[it][i]) * w.advance[i];
        const float last = first + static_cast<float>(r.count[it][i] - 1) * w.advance[i];
        lo = std::min(lo, first);
        hi = std::max(hi, last);
      }
      worst = std::max(worst, hi - lo);
    }
    // (At full pace from the common start, lane 31's last sample, step 908, lies 908 · 0.04 = 36 planes past lane
    // 0's at the same step.)
    EXPECT_LT(worst, static_cast<float>(unroll) * 0.44f + 1e-3f) << "unroll " << unroll;
    // The steep lanes wait, and the warp still needs no more than its budget.
    EXPECT_LE(r.iterations, r.budget);
    EXPECT_GE(r.iterations, (w.n[0] + unroll - 1) / unroll);
    for (const int f : r.forced) EXPECT_EQ(f, 0);
  }
}

TEST(PlaneTracking, ALaneAheadWaitsForTheFrontAndALaneParallelToThePlanesCannotHoldTheWarp) {
  // Lane 1's first sample lies 100 steps' worth of planes further along the march than lane 0's (same advance): it
  // waits until the front is within a step of its plane.
  {
    const TrackedWarp w{{0.f, 50.f}, {0.5f, 0.5f}, {300, 100}};
    const TrackRun r = run_tracking(w, 1);
    int start = -1;
    for (std::size_t it = 0; it < r.count.size() && start < 0; ++it) {
      if (r.count[it][1] > 0) start = static_cast<int>(it);
    }
    EXPECT_EQ(start, 100);
    EXPECT_EQ(r.iterations, 300);
  }
  // Lane 0 lies on the front's plane and never leaves it (a ray parallel to the planes): the others take nothing
  // until they must to finish within the budget, which then holds.
  {
    const TrackedWarp w{{0.f, 1.f, 2.f}, {0.f, 0.5f, 0.5f}, {400, 400, 40}};
    const TrackRun r = run_tracking(w, 2);
    EXPECT_LE(r.iterations, r.budget);
    EXPECT_EQ(r.taken[1], 400);
    EXPECT_GT(r.forced[1], 0);
    EXPECT_EQ(r.count[0][1], 0);  // lane 1 waited at first
  }
}

}  // namespace
}  // namespace brickyard::gpu
