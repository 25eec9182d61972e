// The Raycaster in a build without CUDA: it cannot be constructed, so none of its other members is ever reached.
#include "gpu/raycaster.hpp"

#if !BRICKYARD_HAVE_CUDA
#include <stdexcept>

namespace brickyard::gpu {

struct Raycaster::Impl {};

namespace {
[[noreturn]] void unavailable() { throw std::runtime_error("Raycaster: built without CUDA (BRICKYARD_CUDA=OFF)"); }
}  // namespace

Raycaster::Raycaster(const BrickGrid&, const ProceduralSpec&, VoxelType) { unavailable(); }
Raycaster::Raycaster(const BrickGrid&, const ProceduralSpec&, VoxelType, std::span<const BrickId>) { unavailable(); }
Raycaster::Raycaster(const BrickGrid&, const HostVolume&) { unavailable(); }
Raycaster::Raycaster(const BrickGrid&, const VolumeFile&, std::span<const BrickId>) { unavailable(); }
Raycaster::~Raycaster() = default;
Raycaster::Raycaster(Raycaster&&) noexcept = default;
Raycaster& Raycaster::operator=(Raycaster&&) noexcept = default;
void Raycaster::set_settings(const RenderSettings&) { unavailable(); }
void Raycaster::set_unroll(int) { unavailable(); }
void Raycaster::set_kernel_shape(const KernelShape&) { unavailable(); }
void Raycaster::set_ray_order(const RayOrder&) { unavailable(); }
std::vector<SubImage> Raycaster::render_jobs(const Camera&, std::span<const JobSpec>, KernelMode) { unavailable(); }
Image Raycaster::render_frame(const Camera&, std::span<const JobSpec>) { unavailable(); }
void Raycaster::time_jobs(const Camera&, std::span<const JobSpec>, std::span<float>, KernelMode) { unavailable(); }
std::vector<std::int64_t> Raycaster::count_samples(const Camera&, std::span<const JobSpec>) { unavailable(); }
std::vector<std::uint8_t> Raycaster::download_brick(BrickId) const { unavailable(); }
std::int64_t Raycaster::texture_bytes() const { unavailable(); }
double Raycaster::fetch_sweep_gsps(int, float, int) { unavailable(); }

}  // namespace brickyard::gpu
#endif
