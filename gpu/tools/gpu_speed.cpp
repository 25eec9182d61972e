// brickyard_gpu_speed: the raycaster's speed on the GPU. Samples/s of the raycaster (transfer function and
// compositing on) on a whole procedural volume in one texture and in bricks, as a fraction of a pure trilinear
// fetch kernel run in the same process; per-job launch overhead. Prints a table on stderr and one JSON document on
// stdout.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "gpu/device_info.hpp"
#include "gpu/raycaster.hpp"

namespace {

using namespace brickyard;

struct Options {
  std::int64_t volume{1024};
  std::int64_t brick_size{352};
  int image{1024};
  int repeats{7};
  bool quick{false};  // the sweep and the headline view's leading orders only (comparing builds)
};

// Bad arguments: one line naming the option, exit 2.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    // A positive integer, the whole argument.
    const auto count = [&](long long max) -> long long {
      if (i + 1 >= argc) throw UsageError(a + ": expected a value");
      const std::string v = argv[++i];
      std::size_t used = 0;
      long long n = 0;
      try {
        n = std::stoll(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v.size() || n < 1 || n > max) {
        throw UsageError(a + " " + v + ": expected an integer from 1 to " + std::to_string(max));
      }
      return n;
    };
    if (a == "--volume") {
      o.volume = count(4096);
    } else if (a == "--brick-size") {
      o.brick_size = count(4096);
    } else if (a == "--image") {
      o.image = static_cast<int>(count(16384));
    } else if (a == "--repeats") {
      o.repeats = static_cast<int>(count(1000));
    } else if (a == "--quick") {
      o.quick = true;
    } else if (a == "--help") {
      std::cerr
          << "usage: brickyard_gpu_speed [--volume N] [--brick-size S] [--image N] [--repeats R] [--quick]\n"
             "  --quick  only the sweeps and, on the oblique whole-volume view, tiles 32x8, line-y-sync-z, auto\n"
             "           and tiles-sync-z (8x16, 32x8), and 8x16-morton tiles with and without sync-z, at unroll\n"
             "           1, 2 and 4, rendering and fetch-only\n";
      std::exit(0);
    } else {
      throw UsageError("unknown option " + a + " (see --help)");
    }
  }
  return o;
}

double median_sum_ms(gpu::Raycaster& rc, const Camera& cam, const std::vector<gpu::JobSpec>& jobs, int repeats,
                     gpu::KernelMode mode) {
  std::vector<float> ms(jobs.size());
  std::vector<double> totals;
  rc.time_jobs(cam, jobs, ms, mode);  // warm-up
  for (int r = 0; r < repeats; ++r) {
    rc.time_jobs(cam, jobs, ms, mode);
    double s = 0;
    for (float v : ms) s += v;
    totals.push_back(s);
  }
  std::sort(totals.begin(), totals.end());
  return totals[totals.size() / 2];
}

// Every compiled kernel shape with every unroll, set on `rc` in turn before f(shape, unroll).
template <class F>
void for_each_kernel(gpu::Raycaster& rc, F&& f) {
  for (const gpu::KernelShape& shape : gpu::kKernelShapes) {
    rc.set_kernel_shape(shape);
    for (const int unroll : {1, 2, 4, 8}) {
      rc.set_unroll(unroll);
      f(shape, unroll);
    }
  }
}

// The synchronised tiles the benchmark compares with the plain ones.
constexpr gpu::RayOrder kTilesSyncZ{-1, 2};

// Tiles (the kernel shape set on the raycaster) and every line order: a line axis with no sync axis or another one,
// auto, then the tracking orders and auto-track (last, so that gpu/device-profile.sh's launch numbers of the others
// stay).
std::vector<gpu::RayOrder> line_orders() {
  std::vector<gpu::RayOrder> v{gpu::RayOrder{}};
  for (int line = 0; line < 3; ++line) {
    for (int sync = -1; sync < 3; ++sync) {
      if (sync != line) v.push_back({line, sync});
    }
  }
  v.push_back({gpu::kAutoLine, -1});
  for (int line = 0; line < 3; ++line) {
    for (int sync = 0; sync < 3; ++sync) {
      if (sync != line) v.push_back({line, sync, true});
    }
  }
  v.push_back({gpu::kAutoLine, -1, true});
  return v;
}

// The fastest (smallest) median frame time over `unrolls` with the raycaster's current shape and order; the unroll
// that gave it goes to *best_unroll.
double fastest_ms(gpu::Raycaster& rc, const Camera& cam, const std::vector<gpu::JobSpec>& jobs, int repeats,
                  std::initializer_list<int> unrolls, int* best_unroll) {
  double best = 0;
  for (const int unroll : unrolls) {
    rc.set_unroll(unroll);
    const double ms = median_sum_ms(rc, cam, jobs, repeats, gpu::KernelMode::render);
    if (best == 0 || ms < best) best = ms, *best_unroll = unroll;
  }
  return best;
}

double gsps(std::int64_t samples, double ms) { return static_cast<double>(samples) / (ms * 1e-3) * 1e-9; }

std::int64_t total(const std::vector<std::int64_t>& v) {
  std::int64_t s = 0;
  for (auto x : v) s += x;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "brickyard_gpu_speed: " << e.what() << "\n";
    return 2;
  }
  try {
    const gpu::DeviceInfo dev = gpu::query_device();
    if (!dev.available) throw std::runtime_error("no CUDA device: " + dev.why_unavailable);
    const Extent3 vol{o.volume, o.volume, o.volume};
    const double c = 0.5 * static_cast<double>(o.volume);
    // The whole volume in view, seen obliquely: distance 2·N from the centre covers ±0.54·N at 30°.
    const Vec3 dir = normalize(Vec3{1.0, 0.8, 0.6});
    const CameraPose pose{Vec3{c, c, c} + dir * (2.0 * static_cast<double>(o.volume)), Vec3{c, c, c}};
    const Camera cam = make_camera(pose, 30.0, o.image, o.image);
    // The whole volume from 2·N away, rays running along the unit vector a.
    const auto view_along = [&](Vec3 a) {
      return make_camera({Vec3{c, c, c} - a * (2.0 * static_cast<double>(o.volume)), Vec3{c, c, c}}, 30.0, o.image,
                         o.image);
    };
    const gpu::ProceduralSpec spec{gpu::ProceduralKind::shells, 1};

    std::string json = "{\"gpu\":\"" + dev.name + "\",\"driver\":\"" + dev.driver_version + "\",\"cuda\":\"" +
                       dev.runtime_version + "\",\"volume\":" + std::to_string(o.volume) +
                       ",\"image\":" + std::to_string(o.image);
    std::fprintf(stderr, "%s (driver %s, runtime CUDA %s), %lld^3 uint16 shells, %d^2 image\n", dev.name.c_str(),
                 dev.driver_version.c_str(), dev.runtime_version.c_str(), static_cast<long long>(o.volume), o.image);

    double sweep = 0, best_render = 0, best_fetch = 0;
    int best_unroll = 0;
    gpu::KernelShape best_shape = gpu::kKernelShapes[0];
    {
      const BrickGrid whole(vol, o.volume);
      gpu::Raycaster rc(whole, spec, gpu::VoxelType::uint16);
      const std::vector<gpu::JobSpec> jobs{{BrickId(0), whole.voxels(BrickId(0))}};
      // The reference is the fastest of three pure sweeps: whole columns at voxel centres in z (no z interpolation
      // weight), whole columns between centres, and 32-voxel chunks of columns (more threads in flight).
      struct Sweep {
        const char* name;
        float z_offset;
        int z_chunk;
      };
      json += ",\"sweeps\":[";
      for (const Sweep& sw : {Sweep{"columns, z at centres", 0.5f, 0}, Sweep{"columns, z between centres", 0.29f, 0},
                              Sweep{"32-voxel chunks, z between", 0.29f, 32}}) {
        const double g = rc.fetch_sweep_gsps(o.repeats, sw.z_offset, sw.z_chunk);
        std::fprintf(stderr, "pure trilinear sweep (%-27s) %7.1f G samples/s\n", sw.name, g);
        json += std::string(sweep == 0 ? "" : ",") + "{\"name\":\"" + sw.name +
                "\",\"z_offset\":" + std::to_string(sw.z_offset) + ",\"z_chunk\":" + std::to_string(sw.z_chunk) +
                ",\"gsps\":" + std::to_string(g) + "}";
        sweep = std::max(sweep, g);
      }
      const std::int64_t samples = total(rc.count_samples(cam, jobs));
      std::fprintf(stderr, "reference (fastest sweep)            %7.1f G samples/s\n", sweep);
      std::fprintf(stderr, "samples of the view                  %7.3f G\n", static_cast<double>(samples) * 1e-9);
      std::fprintf(stderr, "%-12s %6s %12s %12s %9s %9s\n", "shape", "unroll", "fetch G/s", "raycast G/s", "% fetch",
                   "% sweep");
      json += "],\"samples\":" + std::to_string(samples) + ",\"sweep_gsps\":" + std::to_string(sweep);
      if (o.quick) {
        // The orders that lead on the oblique view, to compare builds in a short run.
        struct Entry {
          gpu::KernelShape shape;
          gpu::RayOrder order;
        };
        // 8x16-morton: the same 8x4-pixel warps as 8x16, with 2x2 quads of lanes instead of 4x1 (the texture unit
        // filters a quad of lanes per wavefront).
        const gpu::KernelShape s8x16 = gpu::parse_kernel_shape("8x16"), s32x8 = gpu::parse_kernel_shape("32x8"),
                               s8x16m = gpu::parse_kernel_shape("8x16-morton");
        json += ",\"quick\":[";
        bool first = true;
        for (const Entry& e :
             {Entry{s32x8, {}}, Entry{s8x16, {1, 2}}, Entry{s8x16, {gpu::kAutoLine, -1}}, Entry{s8x16, kTilesSyncZ},
              Entry{s32x8, kTilesSyncZ}, Entry{s8x16m, {}}, Entry{s8x16m, kTilesSyncZ}}) {
          rc.set_kernel_shape(e.shape);
          rc.set_ray_order(e.order);
          for (const int unroll : {1, 2, 4}) {
            rc.set_unroll(unroll);
            const double r = gsps(samples, median_sum_ms(rc, cam, jobs, o.repeats, gpu::KernelMode::render));
            const double f = gsps(samples, median_sum_ms(rc, cam, jobs, o.repeats, gpu::KernelMode::fetch_only));
            std::fprintf(stderr, "quick, %-8s %-14s unroll %d raycast %7.1f G/s (%5.1f%% sweep) fetch %7.1f G/s\n",
                         gpu::to_string(e.shape).c_str(), gpu::to_string(e.order).c_str(), unroll, r, 100 * r / sweep,
                         f);
            json += std::string(first ? "" : ",") + "{\"shape\":\"" + gpu::to_string(e.shape) + "\",\"order\":\"" +
                    gpu::to_string(e.order) + "\",\"unroll\":" + std::to_string(unroll) +
                    ",\"render_gsps\":" + std::to_string(r) + ",\"fetch_gsps\":" + std::to_string(f) + "}";
            first = false;
          }
        }
        std::cout << json << "]}\n";
        return 0;
      }
      json += ",\"variants\":[";
      bool first = true;
      for_each_kernel(rc, [&](const gpu::KernelShape& shape, int unroll) {
        const double fetch_ms = median_sum_ms(rc, cam, jobs, o.repeats, gpu::KernelMode::fetch_only);
        const double render_ms = median_sum_ms(rc, cam, jobs, o.repeats, gpu::KernelMode::render);
        const double f = gsps(samples, fetch_ms);
        const double r = gsps(samples, render_ms);
        std::fprintf(stderr, "%-12s %6d %12.1f %12.1f %8.1f%% %8.1f%%\n", gpu::to_string(shape).c_str(), unroll, f, r,
                     100 * r / f, 100 * r / sweep);
        json += std::string(first ? "" : ",") + "{\"shape\":\"" + gpu::to_string(shape) +
                "\",\"unroll\":" + std::to_string(unroll) + ",\"fetch_ms\":" + std::to_string(fetch_ms) +
                ",\"render_ms\":" + std::to_string(render_ms) + ",\"fetch_gsps\":" + std::to_string(f) +
                ",\"render_gsps\":" + std::to_string(r) + "}";
        first = false;
        if (r > best_render) {
          best_render = r;
          best_fetch = f;
          best_unroll = unroll;
          best_shape = shape;
        }
      });
      json += "]";
      rc.set_unroll(best_unroll);
      rc.set_kernel_shape(best_shape);
      // Other views of the same volume: along the z axis (rays cross the texture's slices, pixels follow its rows),
      // along x and along the diagonal, with every shape at the best unroll (which shape suits which view).
      json += ",\"views\":[";
      first = true;
      for (const Vec3 axis : {Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{1, 1, 1}}) {
        const Vec3 a = normalize(axis);
        const Camera view = view_along(a);
        const std::int64_t n = total(rc.count_samples(view, jobs));
        for (const gpu::KernelShape& shape : gpu::kKernelShapes) {
          rc.set_kernel_shape(shape);
          const double ms = median_sum_ms(rc, view, jobs, o.repeats, gpu::KernelMode::render);
          const double g = gsps(n, ms);
          std::fprintf(stderr, "view from -(%.0f,%.0f,%.0f), %-12s raycast %7.1f G/s (%.3f ms)\n", axis.x, axis.y,
                       axis.z, gpu::to_string(shape).c_str(), g, ms);
          json += std::string(first ? "" : ",") + "{\"axis\":[" + std::to_string(axis.x) + "," +
                  std::to_string(axis.y) + "," + std::to_string(axis.z) + "],\"shape\":\"" + gpu::to_string(shape) +
                  "\",\"samples\":" + std::to_string(n) + ",\"ms\":" + std::to_string(ms) +
                  ",\"gsps\":" + std::to_string(g) + "}";
          first = false;
        }
      }
      json += "]";
      rc.set_kernel_shape(best_shape);
      gpu::RenderSettings ert;
      ert.ert_opacity = 0.99;
      rc.set_settings(ert);
      const double ert_ms = median_sum_ms(rc, cam, jobs, o.repeats, gpu::KernelMode::render);
      std::fprintf(stderr, "early ray termination at 0.99: %.3f ms (lattice samples / time = %.1f G/s)\n", ert_ms,
                   gsps(samples, ert_ms));
      json += ",\"best_unroll\":" + std::to_string(best_unroll) + ",\"best_shape\":\"" + gpu::to_string(best_shape) +
              "\",\"best_render_gsps\":" + std::to_string(best_render) + ",\"ert_ms\":" + std::to_string(ert_ms);
      // Line orders (gpu/raycaster.hpp RayOrder) on the oblique view and the three others, without early ray
      // termination, at unroll 1, 2 and 4; fetch-only too on the oblique view. (Last, so that the launches above keep
      // the order gpu/device-profile.sh counts on.)
      rc.set_settings(gpu::RenderSettings{});
      json += ",\"orders\":[";
      first = true;
      const Vec3 order_views[] = {dir * -1.0, Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{1, 1, 1}};
      for (const Vec3& axis : order_views) {
        const Vec3 a = normalize(axis);
        const bool oblique = &axis == &order_views[0];
        const Camera view = view_along(a);
        const std::int64_t n = total(rc.count_samples(view, jobs));
        for (const gpu::RayOrder order : line_orders()) {
          rc.set_ray_order(order);
          for (const int unroll : {1, 2, 4}) {
            rc.set_unroll(unroll);
            const double ms = median_sum_ms(rc, view, jobs, o.repeats, gpu::KernelMode::render);
            const double g = gsps(n, ms);
            double f = 0;
            if (oblique) f = gsps(n, median_sum_ms(rc, view, jobs, o.repeats, gpu::KernelMode::fetch_only));
            std::fprintf(stderr,
                         "order, rays along (%.2f,%.2f,%.2f) %-14s unroll %d raycast %7.1f G/s (%5.1f%% sweep)%s\n",
                         a.x, a.y, a.z, gpu::to_string(order).c_str(), unroll, g, 100 * g / sweep,
                         oblique ? (" fetch " + std::to_string(static_cast<int>(f + 0.5)) + " G/s").c_str() : "");
            json += std::string(first ? "" : ",") + "{\"axis\":[" + std::to_string(a.x) + "," + std::to_string(a.y) +
                    "," + std::to_string(a.z) + "],\"order\":\"" + gpu::to_string(order) +
                    "\",\"unroll\":" + std::to_string(unroll) + ",\"samples\":" + std::to_string(n) +
                    ",\"ms\":" + std::to_string(ms) + ",\"gsps\":" + std::to_string(g) +
                    (oblique ? ",\"fetch_gsps\":" + std::to_string(f) : std::string()) + "}";
            first = false;
          }
        }
      }
      json += "]";
      // Tiles against auto and auto-track on frames spread over the camera path (one job for the whole volume, no
      // early ray termination): whether auto's choice holds beyond the four views above.
      {
        CameraPathParams path;
        path.volume = vol;
        const std::vector<CameraPose> poses = camera_path(path);
        // auto and auto-track, each against the tiles and the sweep: its name (its JSON key with _ for -), order,
        // and per frame its speed over the tiles' and its share of the sweep.
        struct Contender {
          std::string name;
          gpu::RayOrder order;
          std::vector<double> ratios, shares;
        };
        Contender contenders[] = {{"auto", {gpu::kAutoLine, -1}, {}, {}},
                                  {"auto-track", {gpu::kAutoLine, -1, true}, {}, {}}};
        const auto key = [](std::string name) {
          std::replace(name.begin(), name.end(), '-', '_');
          return name;
        };
        json += ",\"path\":[";
        bool first_frame = true;
        // All at the same unrolls, each at its fastest.
        for (std::size_t f = 0; f < poses.size(); f += std::max<std::size_t>(1, poses.size() / 16)) {
          const Camera view = make_camera(poses[f], 30.0, o.image, o.image);
          const std::int64_t n = total(rc.count_samples(view, jobs));
          if (n == 0) continue;
          int tiles_unroll = 1;
          rc.set_ray_order({});
          const double tiles = gsps(n, fastest_ms(rc, view, jobs, o.repeats, {1, 2, 4}, &tiles_unroll));
          std::fprintf(stderr, "path frame %4zu (%.3f G samples): tiles %7.1f G/s (unroll %d)", f,
                       static_cast<double>(n) * 1e-9, tiles, tiles_unroll);
          json += std::string(first_frame ? "" : ",") + "{\"frame\":" + std::to_string(f) +
                  ",\"samples\":" + std::to_string(n) + ",\"tiles_gsps\":" + std::to_string(tiles) +
                  ",\"tiles_unroll\":" + std::to_string(tiles_unroll);
          first_frame = false;
          for (Contender& con : contenders) {
            int unroll = 1;
            rc.set_ray_order(con.order);
            const double g = gsps(n, fastest_ms(rc, view, jobs, o.repeats, {1, 2, 4}, &unroll));
            std::fprintf(stderr, ", %s %7.1f G/s (unroll %d) = %5.1f%% sweep", con.name.c_str(), g, unroll,
                         100 * g / sweep);
            json += ",\"" + key(con.name) + "_gsps\":" + std::to_string(g) + ",\"" + key(con.name) +
                    "_unroll\":" + std::to_string(unroll);
            con.ratios.push_back(g / tiles);
            con.shares.push_back(g / sweep);
          }
          std::fprintf(stderr, "\n");
          json += "}";
        }
        json += "]";
        for (Contender& con : contenders) {
          if (con.ratios.empty()) continue;
          std::sort(con.ratios.begin(), con.ratios.end());
          std::sort(con.shares.begin(), con.shares.end());
          std::fprintf(stderr,
                       "path, %zu frames: %s / tiles median %.3f (min %.3f, max %.3f); %s %% sweep median %.1f%% "
                       "(min %.1f%%)\n",
                       con.ratios.size(), con.name.c_str(), con.ratios[con.ratios.size() / 2], con.ratios.front(),
                       con.ratios.back(), con.name.c_str(), 100 * con.shares[con.shares.size() / 2],
                       100 * con.shares.front());
        }
      }
      // Synchronised tiles (tiles-sync-z) against plain tiles in every shape, on the oblique and the diagonal view,
      // each at its fastest of unroll 1, 2 and 4: whether warps of compact screen tiles that step through the slices
      // together beat the lines (a line's 32 samples at one step spread over 32 voxels of a slice).
      // gpu/device-profile.sh finds these kernels by name (their last template argument, 1, is the sync).
      // The plain tiles and tiles-sync-z of the current shape on one view of n samples, each at its fastest of unroll
      // 1, 2 and 4, and their JSON fields (closing the object).
      struct TilesAndSync {
        double plain{0}, synced{0};
        int plain_unroll{1}, sync_unroll{1};
        [[nodiscard]] std::string json_fields() const {
          return ",\"tiles_gsps\":" + std::to_string(plain) + ",\"tiles_unroll\":" + std::to_string(plain_unroll) +
                 ",\"tiles_sync_z_gsps\":" + std::to_string(synced) +
                 ",\"tiles_sync_z_unroll\":" + std::to_string(sync_unroll) + "}";
        }
      };
      const auto tiles_and_sync = [&](const Camera& view, std::int64_t n) {
        TilesAndSync t;
        rc.set_ray_order({});
        t.plain = gsps(n, fastest_ms(rc, view, jobs, o.repeats, {1, 2, 4}, &t.plain_unroll));
        rc.set_ray_order(kTilesSyncZ);
        t.synced = gsps(n, fastest_ms(rc, view, jobs, o.repeats, {1, 2, 4}, &t.sync_unroll));
        return t;
      };
      json += ",\"tiles_sync\":[";
      first = true;
      for (const Vec3& axis : {order_views[0], order_views[3]}) {
        const Vec3 a = normalize(axis);
        const Camera view = view_along(a);
        const std::int64_t n = total(rc.count_samples(view, jobs));
        for (const gpu::KernelShape& shape : gpu::kKernelShapes) {
          rc.set_kernel_shape(shape);
          const TilesAndSync t = tiles_and_sync(view, n);
          std::fprintf(stderr,
                       "tiles-sync-z, rays along (%.2f,%.2f,%.2f) %-12s tiles %7.1f G/s (unroll %d), tiles-sync-z "
                       "%7.1f G/s (unroll %d) = %5.1f%% sweep\n",
                       a.x, a.y, a.z, gpu::to_string(shape).c_str(), t.plain, t.plain_unroll, t.synced, t.sync_unroll,
                       100 * t.synced / sweep);
          json += std::string(first ? "" : ",") + "{\"axis\":[" + std::to_string(a.x) + "," + std::to_string(a.y) +
                  "," + std::to_string(a.z) + "],\"shape\":\"" + gpu::to_string(shape) + "\"" + t.json_fields();
          first = false;
        }
      }
      json += "]";
      // tiles-sync-z beyond the two views above, against the plain tiles, both 8x16 (the default shape) at their
      // fastest of unroll 1, 2 and 4: along z, along x (where the line model predicts idle lanes, since the rays
      // barely advance along z) and on frames spread over the camera path, as for auto above. Whether it can be the
      // default. (After the sections above, so that gpu/device-profile.sh's launch numbers for them hold.)
      {
        rc.set_kernel_shape(gpu::kKernelShapes[0]);
        std::vector<std::pair<std::string, Camera>> views{{"along z", view_along(Vec3{0, 0, 1})},
                                                          {"along x", view_along(Vec3{1, 0, 0})}};
        CameraPathParams path;
        path.volume = vol;
        const std::vector<CameraPose> poses = camera_path(path);
        for (std::size_t f = 0; f < poses.size(); f += std::max<std::size_t>(1, poses.size() / 16)) {
          views.emplace_back("path frame " + std::to_string(f), make_camera(poses[f], 30.0, o.image, o.image));
        }
        std::vector<double> ratios, shares;
        json += ",\"tiles_sync_more\":[";
        first = true;
        for (const auto& [name, view] : views) {
          const std::int64_t n = total(rc.count_samples(view, jobs));
          if (n == 0) continue;
          const TilesAndSync t = tiles_and_sync(view, n);
          std::fprintf(stderr,
                       "tiles-sync-z 8x16, %-15s tiles %7.1f G/s (unroll %d), tiles-sync-z %7.1f G/s (unroll %d) = "
                       "%5.1f%% sweep, %.3f x tiles\n",
                       name.c_str(), t.plain, t.plain_unroll, t.synced, t.sync_unroll, 100 * t.synced / sweep,
                       t.synced / t.plain);
          json += std::string(first ? "" : ",") + "{\"view\":\"" + name + "\",\"samples\":" + std::to_string(n) +
                  t.json_fields();
          first = false;
          if (name.rfind("path", 0) == 0) {
            ratios.push_back(t.synced / t.plain);
            shares.push_back(t.synced / sweep);
          }
        }
        json += "]";
        if (!ratios.empty()) {
          std::sort(ratios.begin(), ratios.end());
          std::sort(shares.begin(), shares.end());
          std::fprintf(stderr,
                       "path, %zu frames: tiles-sync-z / tiles (8x16) median %.3f (min %.3f, max %.3f); tiles-sync-z "
                       "%% sweep median %.1f%% (min %.1f%%)\n",
                       ratios.size(), ratios[ratios.size() / 2], ratios.front(), ratios.back(),
                       100 * shares[shares.size() / 2], 100 * shares.front());
        }
      }
      rc.set_kernel_shape(best_shape);
      rc.set_ray_order({});
      rc.set_unroll(best_unroll);
    }
    {
      const BrickGrid grid(vol, o.brick_size);
      gpu::Raycaster rc(grid, spec, gpu::VoxelType::uint16);
      rc.set_unroll(best_unroll);
      rc.set_kernel_shape(best_shape);
      std::vector<gpu::JobSpec> jobs;
      for (std::int32_t b = 0; b < grid.brick_count(); ++b) jobs.push_back({BrickId(b), grid.voxels(BrickId(b))});
      const std::int64_t samples = total(rc.count_samples(cam, jobs));
      const double ms = median_sum_ms(rc, cam, jobs, o.repeats, gpu::KernelMode::render);
      const double g = gsps(samples, ms);
      std::fprintf(stderr, "bricked %lld^3 (%d jobs): raycast %.1f G/s (%.3f ms)\n",
                   static_cast<long long>(o.brick_size), grid.brick_count(), g, ms);
      json += ",\"bricked\":{\"brick_size\":" + std::to_string(o.brick_size) +
              ",\"jobs\":" + std::to_string(grid.brick_count()) + ",\"samples\":" + std::to_string(samples) +
              ",\"ms\":" + std::to_string(ms) + ",\"gsps\":" + std::to_string(g) + "}";
      // What a trace times: the bricks as jobs, early ray termination at 0.99. The fastest shape and unroll here
      // (not the one-job view above) is the kernel to capture traces with: on an H100 (2026-12-14) the one-job
      // winner, 32x8 with unroll 1, captured the 352^3 path at half the speed of 8x16 with unroll 4.
      gpu::RenderSettings ert;
      ert.ert_opacity = 0.99;
      rc.set_settings(ert);
      double best_ms = 0;
      gpu::KernelShape trace_shape = gpu::kKernelShapes[0];
      int trace_unroll = 4;
      json += ",\"bricked_ert\":[";
      bool first = true;
      for_each_kernel(rc, [&](const gpu::KernelShape& shape, int unroll) {
        const double e = median_sum_ms(rc, cam, jobs, o.repeats, gpu::KernelMode::render);
        json += std::string(first ? "" : ",") + "{\"shape\":\"" + gpu::to_string(shape) +
                "\",\"unroll\":" + std::to_string(unroll) + ",\"ms\":" + std::to_string(e) + "}";
        first = false;
        if (best_ms == 0 || e < best_ms) {
          best_ms = e;
          trace_shape = shape;
          trace_unroll = unroll;
        }
      });
      // The launch overhead below is measured with the kernel traces are captured with.
      rc.set_kernel_shape(trace_shape);
      rc.set_unroll(trace_unroll);
      std::fprintf(stderr, "bricked, early ray termination at 0.99: fastest %s unroll %d, %.3f ms per frame\n",
                   gpu::to_string(trace_shape).c_str(), trace_unroll, best_ms);
      json +=
          "],\"trace_shape\":\"" + gpu::to_string(trace_shape) + "\",\"trace_unroll\":" + std::to_string(trace_unroll);
      // Launch overhead: jobs whose box lies behind the camera have an empty footprint and launch one block.
      const Vec3 back = pose.eye + (pose.eye - pose.focus);
      const Camera away = make_camera({pose.eye, back}, 30.0, o.image, o.image);
      std::vector<gpu::JobSpec> empty(2000, jobs[0]);
      std::vector<float> t(empty.size());
      rc.time_jobs(away, empty, t);
      rc.time_jobs(away, empty, t);
      std::sort(t.begin(), t.end());
      const double launch_us = 1e3 * t[t.size() / 2];
      std::fprintf(stderr, "per-job overhead (empty job, median of %zu): %.2f us\n", empty.size(), launch_us);
      json += ",\"launch_overhead_us\":" + std::to_string(launch_us);
      // Every order on the bricked frame with early ray termination (what a trace times), each at its fastest unroll
      // (tiles, and tiles-sync-z last, with the trace kernel's shape).
      json += ",\"bricked_ert_orders\":[";
      first = true;
      std::vector<gpu::RayOrder> bricked_orders = line_orders();
      bricked_orders.push_back(kTilesSyncZ);
      for (const gpu::RayOrder order : bricked_orders) {
        rc.set_ray_order(order);
        int unroll = 1;
        const double e = fastest_ms(rc, cam, jobs, o.repeats, {1, 2, 4, 8}, &unroll);
        std::fprintf(stderr, "bricked, early ray termination, %-14s fastest at unroll %d: %.3f ms per frame\n",
                     gpu::to_string(order).c_str(), unroll, e);
        json += std::string(first ? "" : ",") + "{\"order\":\"" + gpu::to_string(order) +
                "\",\"unroll\":" + std::to_string(unroll) + ",\"ms\":" + std::to_string(e) + "}";
        first = false;
      }
      json += "]";
      rc.set_ray_order({});
      rc.set_unroll(trace_unroll);
    }
    std::fprintf(stderr,
                 "best: raycast %.1f G/s = %.1f%% of the fastest pure sweep, %.1f%% of fetch-only rays (shape %s, "
                 "unroll %d)\n",
                 best_render, 100 * best_render / sweep, 100 * best_render / best_fetch,
                 gpu::to_string(best_shape).c_str(), best_unroll);
    json += "}";
    std::cout << json << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "brickyard_gpu_speed: " << e.what() << "\n";
    return 1;
  }
}
