#pragma once
// The CPU reference raycaster: the kernels' math (gpu/ray_math.hpp) over bricks held in host memory with exact
// trilinear weights. Real = float reproduces the GPU's arithmetic operation for operation (the kernels are built
// with -fmad=false), so GPU and CPU differ only by the texture unit's 8-bit weights; Real = double is the exact
// reference of the seam tests. Used by the tests and by any run without a GPU.
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/camera.hpp"
#include "gpu/image.hpp"
#include "gpu/render.hpp"
#include "gpu/volume.hpp"

namespace brickyard::gpu {

enum class Precision { single, double_ };

class CpuRaycaster {
 public:
  // Extracts every brick of `grid` from `volume` with its ghost voxels. Throws std::invalid_argument when the grid's
  // volume is not the volume's extent.
  CpuRaycaster(const HostVolume& volume, const BrickGrid& grid);
  // Only the listed bricks of a procedural volume, each generated alone (gpu/volume.hpp generate_brick): the
  // renderer of one device that holds some bricks. A job on another brick throws std::invalid_argument.
  CpuRaycaster(const BrickGrid& grid, const ProceduralSpec& spec, VoxelType type, std::span<const BrickId> bricks);
  // Only the listed bricks of a volume file, each read alone (gpu/volume.hpp read_brick). Throws
  // std::invalid_argument when the grid's volume is not the file's extent.
  CpuRaycaster(const BrickGrid& grid, const VolumeFile& file, std::span<const BrickId> bricks);

  // Threads that render (default 1): render_job spreads one job's rows over them, render_frame its jobs (each job's
  // rows on one thread). The pixels do not depend on it. Throws std::invalid_argument below 1.
  void set_threads(int threads);
  // Bytes the held bricks take here (float values with their ghost voxels).
  [[nodiscard]] std::int64_t brick_bytes() const;

  // Renders one job into its screen footprint (core's screen_footprint). With `error_bound`, also returns per pixel
  // a bound on how far the GPU's result may lie from this one (Precision::single only): the texture unit's
  // interpolation weights are 8-bit fixed point, so each sample's value may be off by up to
  // (3/256 + 1e-3)·spread of its 8 voxels; the transfer function's slope turns that into a per-sample error ε, and
  // front-to-back compositing into at most E·(1 + P + E) with E = Σε and P the summed premultiplied sample colours.
  [[nodiscard]] SubImage render_job(const Camera& cam, const JobSpec& job, const RenderSettings& settings,
                                    Precision precision, std::vector<float>* error_bound = nullptr) const;
  // What render_frame reports: job_done(job, done) after each job, `done` jobs finished so far, called under a lock.
  struct FrameOptions {
    std::function<void(std::size_t job, std::size_t done)> job_done;
  };
  // All jobs, composited in visibility order.
  [[nodiscard]] Image render_frame(const Camera& cam, std::span<const JobSpec> jobs, const RenderSettings& settings,
                                   Precision precision, const FrameOptions& options) const;
  [[nodiscard]] Image render_frame(const Camera& cam, std::span<const JobSpec> jobs, const RenderSettings& settings,
                                   Precision precision) const {
    return render_frame(cam, jobs, settings, precision, FrameOptions{});
  }
  // Lattice samples inside the job box over the pixels of its footprint, in the GPU's single precision.
  [[nodiscard]] std::int64_t count_samples(const Camera& cam, const JobSpec& job, double step) const;

  [[nodiscard]] const BrickGrid& grid() const { return grid_; }

 private:
  const BrickVoxels& brick(BrickId b) const;
  // render_job with the job's rows on `threads` threads.
  SubImage render_rows(const Camera& cam, const JobSpec& job, const RenderSettings& settings, Precision precision,
                       std::vector<float>* error_bound, int threads) const;
  // Holds the listed bricks (each once), their voxels from load(box).
  void hold(std::span<const BrickId> bricks, const std::function<BrickVoxels(const VoxelBox&)>& load);

  BrickGrid grid_;
  std::vector<BrickVoxels> bricks_;
  std::vector<std::int32_t> slot_;  // brick id → index into bricks_, -1 where not held
  int threads_{1};
};

// CpuRaycaster::count_samples without a volume: it needs only the camera and the job's box.
std::int64_t count_job_samples(const Camera& cam, const JobSpec& job, double step);

// One job per brick, whole bricks.
std::vector<JobSpec> brick_jobs(const BrickGrid& grid);

}  // namespace brickyard::gpu
