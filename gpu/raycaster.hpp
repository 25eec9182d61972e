#pragma once
// The CUDA raycaster behind a host interface with no CUDA types. One 3D texture per brick with one ghost voxel per
// side (8-bit and 16-bit read as normalised floats, or float), trilinear sampling by the texture unit, the transfer
// function in shared memory, front-to-back compositing in fp32, optional early ray termination; a job renders its
// screen footprint into an RGBA fp32 sub-image. Every failing CUDA call throws std::runtime_error naming the call
// and the error ("cudaMalloc3DArray: cudaErrorMemoryAllocation"). In a build without CUDA every constructor throws
// std::runtime_error("built without CUDA").
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "gpu/image.hpp"
#include "gpu/render.hpp"
#include "gpu/volume.hpp"

namespace brickyard::gpu {

// How a job kernel's threads cover its footprint: blocks of block_x × block_y pixels; a warp takes 32 consecutive
// threads, x fastest (a block_x × 32/block_x pixel tile when block_x ≤ 32), or, with `morton`, the threads' index
// bits interleaved (x bit 0, y bit 0, x bit 1, …) so that a warp and every quad of lanes cover squares.
struct KernelShape {
  int block_x{8}, block_y{16};
  bool morton{false};
  friend bool operator==(const KernelShape&, const KernelShape&) = default;
};
// The shapes the kernels are compiled for; the first is the default. brickyard_gpu_speed measures them all.
inline constexpr KernelShape kKernelShapes[] = {{8, 16, false}, {8, 16, true},  {16, 8, false},
                                                {32, 4, false}, {4, 32, false}, {16, 16, true},
                                                {8, 8, true},   {32, 8, false}, {32, 32, true}};
// "8x16", or "8x16-morton".
std::string to_string(const KernelShape& s);
// The compiled shape named `name` (as to_string writes it); throws std::invalid_argument listing them otherwise.
KernelShape parse_kernel_shape(const std::string& name);

// Which rays a warp marches together. By default (line_axis < 0) the kernel shape's screen tiles; with a sync_axis
// (below) as well, the tiles' lanes step through that axis's planes together ("tiles-sync-z"). With line_axis
// 0, 1 or 2, each warp takes a 32-pixel screen line along which that texture axis (x, y, z) projects at the job's
// centre, 8 warps a block, so that a warp's samples at one step lie along the texture's rows, columns or slices
// rather than across them. With sync_axis 0, 1 or 2 as well, each lane of a warp waits before its first sample
// until the warp's samples have reached that sample's plane of the axis, so that the warp steps through the
// axis's planes together ("sync"). With track as well, the lanes keep to the warp's plane for the whole march,
// waiting whenever they get ahead ("track"; the rays of a warp diverge, so a start in step drifts apart). line_axis
// kAutoLine chooses per job: lanes along whichever of x and y lies more across the ray from the eye to the job's
// centre (x on a tie), stepping through the planes of z, the texture's slices (tracking them with track).
// Every order takes the same samples of every ray in the same order, so images are the same bit for bit; only the
// speed differs (README, Speed).
inline constexpr int kAutoLine = 3;
struct RayOrder {
  int line_axis{-1};
  int sync_axis{-1};
  bool track{false};
  friend bool operator==(const RayOrder&, const RayOrder&) = default;
};
// "tiles", "tiles-sync-z", "auto", "auto-track", "line-x", "line-y-sync-x", "line-y-track-z", …
std::string to_string(const RayOrder& o);
// Throws std::invalid_argument unless the order is tiles (−1) with no sync axis (−1) or any (0…2), auto (kAutoLine,
// −1, with or without track), a line (0…2, −1) or a line with a sync axis 0…2 other than its own (lanes spread along
// the line's axis, so they would wait on each other), with or without track. Track needs a line and its sync axis,
// or auto.
void check_ray_order(const RayOrder& o);
// The order named `name` (as to_string writes it); throws std::invalid_argument saying the forms otherwise.
RayOrder parse_ray_order(const std::string& name);
// The ray order and unroll that render bricked frames with early ray termination fastest (gpu/README.md, "Speed"):
// what brickyard trace, render-frame and render use unless told otherwise.
inline constexpr const char* kFastestRayOrder = "tiles-sync-z";
inline constexpr int kFastestUnroll = 8;

enum class KernelMode {
  render,      // transfer function and compositing: the raycaster
  fetch_only,  // the same rays and samples, only summing the texture fetches (the speed benchmark's reference)
};

class Raycaster {
 public:
  // The bricks of `grid` generated on the GPU, voxel for voxel what generate_volume + extract_brick give on the CPU.
  Raycaster(const BrickGrid& grid, const ProceduralSpec& spec, VoxelType type);
  // Only the listed bricks, generated on the GPU (the renderer of one device that holds some of them): every other
  // brick gets a one-voxel placeholder texture, and a job on it throws std::invalid_argument. An empty list: none
  // (a device that holds no brick).
  Raycaster(const BrickGrid& grid, const ProceduralSpec& spec, VoxelType type, std::span<const BrickId> bricks);
  // The bricks of `grid` uploaded from a host volume of the grid's extent.
  Raycaster(const BrickGrid& grid, const HostVolume& volume);
  // Only the listed bricks, each read alone from a volume file of the grid's extent (gpu/volume.hpp
  // read_brick_bytes) and uploaded; every other brick as in the procedural constructor above.
  Raycaster(const BrickGrid& grid, const VolumeFile& file, std::span<const BrickId> bricks);
  ~Raycaster();
  Raycaster(Raycaster&&) noexcept;
  Raycaster& operator=(Raycaster&&) noexcept;
  Raycaster(const Raycaster&) = delete;
  Raycaster& operator=(const Raycaster&) = delete;

  // Uploads the transfer function; the default is RenderSettings{}.
  void set_settings(const RenderSettings& settings);
  // Samples per thread per loop iteration, issued before any is composited (1, 2, 4 or 8; default 4): more fetches
  // in flight per thread. Throws std::invalid_argument otherwise.
  void set_unroll(int samples);
  // One of kKernelShapes (default the first); throws std::invalid_argument otherwise.
  void set_kernel_shape(const KernelShape& shape);
  // Tiles of the kernel shape (the default), lines or auto; throws std::invalid_argument where check_ray_order does.
  void set_ray_order(const RayOrder& order);

  // Each job into its own sub-image, downloaded. With KernelMode::fetch_only a pixel's r holds the sum of its ray's
  // fetched samples (g, b and a are 0): the reference of the speed benchmark, for tests.
  std::vector<SubImage> render_jobs(const Camera& cam, std::span<const JobSpec> jobs,
                                    KernelMode mode = KernelMode::render);
  // All jobs, composited on the GPU in visibility order, downloaded.
  Image render_frame(const Camera& cam, std::span<const JobSpec> jobs);
  // GPU time of every job in milliseconds (ms_out[i] for jobs[i]). The jobs run back to back in one stream with a
  // CUDA event between consecutive jobs; a short kernel holds the GPU until 256 jobs are queued (at most 20 ms),
  // so the host stays ahead of the GPU and its launch rate does not leak into the timings. A job with an empty
  // footprint still launches one block: it costs the launch, as in a real renderer.
  void time_jobs(const Camera& cam, std::span<const JobSpec> jobs, std::span<float> ms_out,
                 KernelMode mode = KernelMode::render);
  // Lattice samples per job, counted by the kernel (the same rays and lattice as the render).
  std::vector<std::int64_t> count_samples(const Camera& cam, std::span<const JobSpec> jobs);
  // Brick b's ghosted voxels as stored in its texture, x fastest, in the voxel type (tests).
  [[nodiscard]] std::vector<std::uint8_t> download_brick(BrickId b) const;
  // Bytes of device memory held by the brick textures.
  [[nodiscard]] std::int64_t texture_bytes() const;

  // Pure trilinear fetch rate of brick 0's texture in G samples/s: one thread per (x, y) voxel column sweeping z
  // (all of it, or chunks of z_chunk > 0 voxels, one thread each), summing fetches at (x + 0.37, y + 0.71,
  // z + z_offset) in texel coordinates; the median of `repeats` timed runs after a warm-up.
  double fetch_sweep_gsps(int repeats, float z_offset = 0.5f, int z_chunk = 0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace brickyard::gpu
