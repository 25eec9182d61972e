// brickyard_line_model: a CPU model of which samples the line-order kernels' warps fetch together (README, Speed).
// For the speed benchmark's views of one whole-volume job (brickyard_gpu_speed), it replays every line order's warps,
// and those of the 8x16 and 32x8 tiles, plain and tiles-sync-z, with the kernels' own layout (gpu/thread_order.hpp),
// ray setup (gpu/ray_math.hpp) and start or tracking rule, one texture instruction at a time, and reports per
// instruction how many lanes and quads of lanes are busy and how many distinct slices (z) and rows (y, z) of voxels its
// trilinear footprints touch. It says nothing about time, and its counts describe the warps rather than predict the
// texture unit: on an H200 (README, Speed) plane tracking halved the slices per instruction but removed under 1% of the
// texture wavefronts. It follows the kernels' schedules lane for lane with their float operations in their order (the
// kernels are built with -fmad=false, and sample positions go through ray_point, fused on both sides or on neither
// under BRICKYARD_FMA), so its decisions are the kernels'; at unroll > 1 plain lines' last partial group is merged
// rather than run by march()'s remainder loop.
//   brickyard_line_model [--volume N] [--image W] [--unroll U] [--sample S]
// --sample S replays every S-th block along and 4·S-th across (1: all, slow at 1024).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.hpp"
#include "core/cost_model.hpp"
#include "gpu/ray_math.hpp"
#include "gpu/raycaster.hpp"
#include "gpu/render.hpp"
#include "gpu/thread_order.hpp"

using namespace brickyard;
using namespace brickyard::gpu;

namespace {

using V3f = V3<float>;

struct Lane {
  V3f d{0.f, 0.f, 1.f};
  int k0{0}, n{0};
};

struct Tally {
  double lanes{0}, quads{0}, slices{0}, rows{0}, instructions{0};
  void add(const std::vector<std::pair<const Lane*, int>>& active, const bool (&lane_on)[32], V3f eye, float step) {
    int q = 0;
    for (int g = 0; g < 8; ++g) q += (lane_on[4 * g] || lane_on[4 * g + 1] || lane_on[4 * g + 2] || lane_on[4 * g + 3]);
    std::set<int> zs;
    std::set<std::pair<int, int>> rs;
    for (const auto& [l, k] : active) {
      // The texture coordinate is the voxel coordinate + 1 (ghost layer); the footprint's low corner is floor(c − ½).
      const V3f c = ray_point(eye, l->d, static_cast<float>(k) * step);  // the kernels' fetch()
      const int y0 = static_cast<int>(std::floor(c.y - 0.5f)), z0 = static_cast<int>(std::floor(c.z - 0.5f));
      for (int dz = 0; dz < 2; ++dz) {
        zs.insert(z0 + dz);
        for (int dy = 0; dy < 2; ++dy) rs.insert({y0 + dy, z0 + dz});
      }
    }
    lanes += static_cast<double>(active.size()) / 32;
    quads += q / 8.0;
    slices += static_cast<double>(zs.size());
    rows += static_cast<double>(rs.size());
    instructions += 1;
  }
};

// One line order's rule: the sync axis (−1: none), tracking, and the unroll.
struct Rule {
  int sync{-1};
  bool track{false};
  int unroll{1};
};

// Replays one warp of the job (lanes with n = 0 lie outside it) under `r`, the kernels' rules, one texture
// instruction at a time into t. `centre` is the job's centre (march_sign), `origin_tex` the eye in texture
// coordinates.
void replay_warp(const Lane (&lanes)[32], int longest, const Rule& r, const RayCamera<float>& rc, V3f centre,
                 V3f origin_tex, float step, Tally& t) {
  const int sync = r.sync, unroll = r.unroll;
  const bool track = r.track;
  // Per lane: the first lattice index of each iteration's samples and how many (the kernels' rules).
  // The first sample's plane, measured the way `sg` along the axis (the kernels' u0).
  const auto first_plane = [&](const Lane& l, float sg) {
    return sg * (axis_of(rc.eye, sync) + static_cast<float>(l.k0) * step * axis_of(l.d, sync));
  };
  // march_synced measures each lane its own ray's way.
  const auto own_way = [&](const Lane& l) { return std::copysign(1.f, axis_of(l.d, sync)); };
  const auto advance = [&](const Lane& l) { return step * std::fabs(axis_of(l.d, sync)); };
  int taken[32] = {}, wait[32] = {};  // tracking: samples taken; sync: steps waited at the start
  if (sync >= 0 && !track) {
    float front = std::numeric_limits<float>::max();
    for (const Lane& l : lanes) {
      if (l.n > 0) front = std::min(front, first_plane(l, own_way(l)));
    }
    for (int i = 0; i < 32; ++i) {
      if (lanes[i].n > 0) {
        wait[i] = sync_wait(first_plane(lanes[i], own_way(lanes[i])) - front, advance(lanes[i]));
      }
    }
  }
  const int budget = track_budget(longest, unroll);
  int iterations = 0;  // without tracking: until the last lane's last sample (the kernels' loops)
  for (int i = 0; i < 32; ++i) {
    if (lanes[i].n > 0) iterations = std::max(iterations, (wait[i] + lanes[i].n + unroll - 1) / unroll);
  }
  // Tracking: march_tracked's way along the axis, and which lanes head that way (the others march at
  // full pace).
  const float sign = sync >= 0 ? march_sign(rc.eye, centre, sync) : 1.f;
  bool tracked[32] = {};
  for (int i = 0; i < 32; ++i) tracked[i] = track && sync >= 0 && axis_of(lanes[i].d, sync) * sign > 0.f;
  for (int it = 0; track || it < iterations; ++it) {
    int slot[32][8];  // per lane and slot of the iteration: the lane's sample index, or −1
    bool any = false;
    if (track) {
      // march_tracked's next plane: the first sample's plane plus the samples taken times the advance.
      float u[32], front = std::numeric_limits<float>::max();
      for (int i = 0; i < 32; ++i) {
        u[i] = first_plane(lanes[i], sign) + static_cast<float>(taken[i]) * advance(lanes[i]);
        if (taken[i] < lanes[i].n && tracked[i]) front = std::min(front, u[i]);
        any = any || taken[i] < lanes[i].n;
      }
      if (!any) break;
      for (int i = 0; i < 32; ++i) {
        const int left = lanes[i].n - taken[i];
        int take = 0;
        if (left > 0) {
          take = tracked[i] ? track_take(u[i] - front, 1.f / advance(lanes[i]), left, budget - it, unroll)
                            : std::min(unroll, left);
        }
        for (int k = 0; k < unroll; ++k) slot[i][k] = k < take ? taken[i] + k : -1;
        taken[i] += take;
      }
    } else {
      // march_synced's slot k of iteration it holds the lane's sample unroll·it + k − wait while in
      // [0, n); plain lines (wait 0) likewise, which merges march()'s remainder loop into the last
      // iteration at unroll > 1.
      for (int i = 0; i < 32; ++i) {
        for (int k = 0; k < unroll; ++k) {
          const int j = unroll * it + k - wait[i];
          slot[i][k] = j >= 0 && j < lanes[i].n ? j : -1;
        }
      }
    }
    for (int k = 0; k < unroll; ++k) {
      std::vector<std::pair<const Lane*, int>> active;
      bool on[32] = {};
      for (int i = 0; i < 32; ++i) {
        if (slot[i][k] >= 0) {
          active.push_back({&lanes[i], lanes[i].k0 + slot[i][k]});
          on[i] = true;
        }
      }
      if (!active.empty()) t.add(active, on, origin_tex, step);
    }
  }
}

// The ray of footprint pixel (x, y) and its lattice range in the box [lo, hi] (the kernels' job_ray); returns its
// sample count.
int setup_lane(Lane& l, const RayCamera<float>& rc, const ScreenRect& rect, int x, int y, V3f lo, V3f hi, float step) {
  l.d = pixel_ray_dir(rc, rect.x0 + x, rect.y0 + y);
  float t_in, t_out;
  int k1 = 0;
  if (ray_box(rc.eye, l.d, lo, hi, t_in, t_out)) lattice_range(t_in, t_out, 1.f / step, l.k0, k1);
  l.n = std::max(0, k1 - l.k0);
  return l.n;
}

void print(const char* view, const std::string& order, const Tally& t) {
  std::printf("%-9s %-17s %6.3f %6.3f %8.2f %8.1f\n", view, order.c_str(), t.lanes / t.instructions,
              t.quads / t.instructions, t.slices / t.instructions, t.rows / t.instructions);
}

int arg(int argc, char** argv, const char* name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == name) {
      char* end = nullptr;
      const long v = std::strtol(argv[i + 1], &end, 10);
      if (*end != '\0' || v < 1 || v > 1 << 20) {
        std::fprintf(stderr, "%s: expected a positive integer, got '%s'\n", name, argv[i + 1]);
        std::exit(2);
      }
      return static_cast<int>(v);
    }
  }
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: brickyard_line_model [--volume N] [--image W] [--unroll 1|2|4|8] [--sample S]\n");
      return 0;
    }
    if ((a != "--volume" && a != "--image" && a != "--unroll" && a != "--sample") || i + 1 >= argc) {
      std::fprintf(stderr, "brickyard_line_model: unknown or incomplete option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  const int volume = arg(argc, argv, "--volume", 1024), image = arg(argc, argv, "--image", 1024);
  const int unroll = arg(argc, argv, "--unroll", 1), sample = arg(argc, argv, "--sample", 4);
  if (unroll != 1 && unroll != 2 && unroll != 4 && unroll != 8) {
    std::fprintf(stderr, "--unroll: expected 1, 2, 4 or 8, got %d\n", unroll);
    return 2;
  }
  const double c = 0.5 * volume;
  const float step = 1.f;
  struct View {
    const char* name;
    Vec3 rays;
  };
  // brickyard_gpu_speed's views: rays along these directions, the eye 2·N from the centre.
  const View views[] = {{"oblique", normalize(Vec3{-1.0, -0.8, -0.6})},
                        {"along z", Vec3{0, 0, 1}},
                        {"along x", Vec3{1, 0, 0}},
                        {"diagonal", normalize(Vec3{1, 1, 1})}};
  std::printf("%-9s %-17s %6s %6s %8s %8s\n", "view", "order", "lanes", "quads", "slices", "rows");
  for (const View& v : views) {
    const Camera cam = make_camera({Vec3{c, c, c} - v.rays * (2.0 * volume), Vec3{c, c, c}}, 30.0, image, image);
    const RayCamera<float> rc = to_ray_camera<float>(cam);
    const VoxelBox box{{0, 0, 0}, {volume, volume, volume}};
    const ScreenRect rect = screen_footprint(cam, to_world(box));
    const int w = rect.x1 - rect.x0, h = rect.y1 - rect.y0;
    const V3f lo{0.f, 0.f, 0.f}, hi{static_cast<float>(volume), static_cast<float>(volume), static_cast<float>(volume)};
    const V3f origin_tex = rc.eye + V3f{1.f, 1.f, 1.f};
    const V3f centre = (lo + hi) * 0.5f;
    for (int line = 0; line < 3; ++line) {
      for (int sync = -1; sync < 3; ++sync) {
        for (const bool track : {false, true}) {
          if (sync == line || (track && sync < 0)) continue;
          const LineLayout layout = axis_line_layout(rc, centre, line);
          int along = 1, across = 1;
          line_blocks(layout, w, h, along, across);
          Tally t;
          for (int by = 0; by < across; by += 4 * sample) {
            for (int bx = 0; bx < along; bx += sample) {
              for (int warp = 0; warp < kLineWarps; ++warp) {
                Lane lanes[32];
                int longest = 0;
                for (int i = 0; i < 32; ++i) {
                  int x, y;
                  line_pixel(layout, bx, by, 32 * warp + i, x, y);
                  if (x < 0 || x >= w || y < 0 || y >= h) continue;
                  longest = std::max(longest, setup_lane(lanes[i], rc, rect, x, y, lo, hi, step));
                }
                if (longest > 0) replay_warp(lanes, longest, {sync, track, unroll}, rc, centre, origin_tex, step, t);
              }
            }
          }
          print(v.name, to_string(RayOrder{line, sync, track}), t);
        }
      }
    }
    // Tiles, plain and synchronised on z (RayOrder tiles-sync-z), in the row-major shapes 8x16 and 32x8, every
    // sample-th block along x and 4·sample-th along y (as for the lines).
    const auto tiles = [&]<int BX, int BY>() {
      for (const int sync : {-1, 2}) {
        Tally t;
        for (int by = 0; by * BY < h; by += 4 * sample) {
          for (int bx = 0; bx * BX < w; bx += sample) {
            for (int warp = 0; warp < BX * BY / 32; ++warp) {
              Lane lanes[32];
              int longest = 0;
              for (int i = 0; i < 32; ++i) {
                int tx, ty;
                thread_pixel<BX, BY, false>(32 * warp + i, tx, ty);  // the job kernel's layout
                const int x = bx * BX + tx, y = by * BY + ty;
                if (x >= w || y >= h) continue;
                longest = std::max(longest, setup_lane(lanes[i], rc, rect, x, y, lo, hi, step));
              }
              if (longest > 0) replay_warp(lanes, longest, {sync, false, unroll}, rc, centre, origin_tex, step, t);
            }
          }
        }
        print(v.name, (sync < 0 ? "tiles " : "tiles-sync-z ") + to_string(KernelShape{BX, BY, false}), t);
      }
    };
    tiles.template operator()<8, 16>();
    tiles.template operator()<32, 8>();
  }
  return 0;
}
