#include <algorithm>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "core/cost_model.hpp"
#include "gpu/cuda_check.cuh"
#include "gpu/ray_math.hpp"
#include "gpu/raycaster.hpp"
#include "gpu/thread_order.hpp"
#include "gpu/volume_gen.hpp"

namespace brickyard::gpu {

namespace {

using V3f = V3<float>;

constexpr long long kHoldMaxNs = 20'000'000;
constexpr std::size_t kReleaseAfterJobs = 256;

enum Mode { kRender = 0, kFetch = 1, kCount = 2 };

struct JobParams {
  cudaTextureObject_t tex;
  float4* out;
  int w, h, x0, y0;
  RayCamera<float> cam;
  V3f lo, hi, origin_tex;
  float step, inv_step, t_stop;
  const float4* tf;
  unsigned long long* counter;
  LineLayout line;  // line order only
  int sync_axis;    // line order: the axis whose planes a warp steps through together, or −1
  float sync_sign;  // tracking: march_sign, the way the job's rays head along sync_axis
};

// BRICKYARD_TF_PAIRS (a CMake option, off by default; timed on an H200, no gain: README Speed): the kernels read the
// transfer function as pairs, entry and difference to the next (tf_lookup_pairs), which saves a subtraction per
// channel and sample and gives the same pixels bit for bit, at twice the shared memory (8 KB a block).
// kernel_table: what the host uploads for them.
#if defined(BRICKYARD_TF_PAIRS)
constexpr int kTfShared = 2 * kTfEntries;
__device__ __forceinline__ Rgba<float> tf_sample(const float4* tf, float v) { return tf_lookup_pairs<float>(tf, v); }
std::array<TfEntry, kTfShared> kernel_table(const TransferFunction& tf) { return tf_pairs(tf); }
#else
constexpr int kTfShared = kTfEntries;
__device__ __forceinline__ Rgba<float> tf_sample(const float4* tf, float v) { return tf_lookup<float>(tf, v); }
const std::array<TfEntry, kTfShared>& kernel_table(const TransferFunction& tf) { return tf.table; }
#endif

__device__ __forceinline__ float fetch(const JobParams& p, V3f d, int k) {
  const float t = static_cast<float>(k) * p.step;
  const V3f q = ray_point(p.origin_tex, d, t);
  return tex3D<float>(p.tex, q.x, q.y, q.z);
}

// Unroll samples are fetched before any is composited, so that many texture requests are in flight per thread.
template <int Unroll>
__device__ __forceinline__ void march(const JobParams& p, const float4* tf, V3f d, int k0, int k1, Rgba<float>& acc,
                                      float& trans) {
  int k = k0;
  for (; k + Unroll <= k1; k += Unroll) {
    float v[Unroll];
#pragma unroll
    for (int i = 0; i < Unroll; ++i) v[i] = fetch(p, d, k + i);
    bool stop = false;
#pragma unroll
    for (int i = 0; i < Unroll; ++i) {
      if (!stop) {
        composite_sample(acc, trans, tf_sample(tf, v[i]));
        stop = trans <= p.t_stop;
      }
    }
    if (stop) return;
  }
  for (; k < k1; ++k) {
    composite_sample(acc, trans, tf_sample(tf, fetch(p, d, k)));
    if (trans <= p.t_stop) return;
  }
}

// The sum of samples k0 … k1 − 1 added in order to `sum`.
template <int Unroll>
__device__ __forceinline__ float march_fetch_only(const JobParams& p, V3f d, int k0, int k1, float sum = 0.f) {
  int k = k0;
  for (; k + Unroll <= k1; k += Unroll) {
    float v[Unroll];
#pragma unroll
    for (int i = 0; i < Unroll; ++i) v[i] = fetch(p, d, k + i);
#pragma unroll
    for (int i = 0; i < Unroll; ++i) sum += v[i];
  }
  for (; k < k1; ++k) sum += fetch(p, d, k);
  return sum;
}

// BRICKYARD_FORCE_OCCUPANCY (a CMake option, off by default, an experiment): enough blocks per SM for 2048 threads,
// so at most 32 registers. By default the render kernels take 40 at unroll 4 and 48 at unroll 8 (75% and 62.5% of
// an SM's threads); forcing 32 gained nothing on an H100 (README, Speed).
#if defined(BRICKYARD_FORCE_OCCUPANCY)
#define BRICKYARD_JOB_BOUNDS(threads) __launch_bounds__((threads), 2048 / (threads))
#else
#define BRICKYARD_JOB_BOUNDS(threads) __launch_bounds__((threads))
#endif

// The ray through pixel (x, y) of the job's footprint and its lattice range [k0, k1) in the job's box (empty for a
// miss).
__device__ __forceinline__ V3f job_ray(const JobParams& p, int x, int y, int& k0, int& k1) {
  const V3f d = pixel_ray_dir(p.cam, p.x0 + x, p.y0 + y);
  float t_in, t_out;
  k0 = 0;
  k1 = 0;
  if (ray_box(p.cam.eye, d, p.lo, p.hi, t_in, t_out)) lattice_range(t_in, t_out, p.inv_step, k0, k1);
  return d;
}

template <int M, int Unroll>
__device__ __forceinline__ void shade(const JobParams& p, const float4* tf, int x, int y) {
  int k0, k1;
  const V3f d = job_ray(p, x, y, k0, k1);
  if constexpr (M == kCount) {
    if (k1 > k0) atomicAdd(p.counter, static_cast<unsigned long long>(k1 - k0));
  } else if constexpr (M == kFetch) {
    p.out[y * p.w + x] = make_float4(march_fetch_only<Unroll>(p, d, k0, k1), 0.f, 0.f, 0.f);
  } else {
    Rgba<float> acc{0.f, 0.f, 0.f, 0.f};
    float trans = 1.f;
    march<Unroll>(p, tf, d, k0, k1, acc, trans);
    p.out[y * p.w + x] = make_float4(acc.r, acc.g, acc.b, 1.f - trans);
  }
}

template <int M>
__device__ __forceinline__ void load_tf(const JobParams& p, float4* tf, int threads) {
  if constexpr (M == kRender) {
    for (int i = static_cast<int>(threadIdx.x); i < kTfShared; i += threads) tf[i] = p.tf[i];
    __syncthreads();
  }
}

// One iteration of a synchronised or tracking march: slot i ∈ [lo, hi) of the Unroll slots fetches lattice sample
// k + i, all before any is composited (render) or summed (fetch-only), in slot order. Returns whether the ray stopped.
template <int M, int Unroll>
__device__ __forceinline__ bool march_slots(const JobParams& p, const float4* tf, V3f d, int k, int lo, int hi,
                                            Rgba<float>& acc, float& trans, float& sum) {
  float v[Unroll];
#pragma unroll
  for (int i = 0; i < Unroll; ++i) {
    v[i] = 0.f;
    if (i >= lo && i < hi) v[i] = fetch(p, d, k + i);
  }
  bool stop = false;
#pragma unroll
  for (int i = 0; i < Unroll; ++i) {
    if (i >= lo && i < hi) {
      if constexpr (M == kRender) {
        if (!stop) {
          composite_sample(acc, trans, tf_sample(tf, v[i]));
          stop = trans <= p.t_stop;
        }
      } else {
        sum += v[i];
      }
    }
  }
  return stop;
}

// Line order with plane synchronisation: the lane whose first sample lies on the earliest plane of p.sync_axis
// (along the march) starts at step 0; each other lane starts `lag` steps later, its first sample's distance from
// that plane over the step's advance along the axis, so that the warp's samples at one step lie near one plane.
// Lanes take their own samples k0 … k0 + n − 1 in order, exactly as march() does, and the warp leaves the loop
// when every lane is done (so no lane may return early: __shfl_xor_sync and __all_sync need the whole warp).
// BRICKYARD_SYNC_LANE_EXIT (a CMake option, on by default: about 2% faster on an H200, README Speed): no vote; after
// the warp's lag each lane marches the rest as march() does and leaves on its own, which saves the done flag, the
// slots' bounds and the vote every step (bash gpu/ptx-loop.sh counts PTX instructions a sample: README, Speed).
// Same samples in the same order, so the same pixels bit for bit.
template <int M, int Unroll>
__device__ __forceinline__ void march_synced(const JobParams& p, const float4* tf, V3f d, int k0, int n,
                                             Rgba<float>& acc, float& trans, float& sum) {
  const float dn = axis_of(d, p.sync_axis);
  const float u =
      n > 0 ? copysignf(1.f, dn) * (axis_of(p.cam.eye, p.sync_axis) + static_cast<float>(k0) * p.step * dn) : 3.0e38f;
  float umin = u;
#pragma unroll
  for (int o = 16; o > 0; o >>= 1) umin = fminf(umin, __shfl_xor_sync(0xffffffffu, umin, o));
  const float lag = u - umin, advance = p.step * fabsf(dn);
  const int j0 = n > 0 ? sync_wait(lag, advance) : 0;
#if defined(BRICKYARD_SYNC_LANE_EXIT)
  // Two phases, no vote. First the warp's lag: steps j < jmax, jmax the warp's largest wait, a count the whole warp
  // shares, so the warp runs them in step and (unless a ray stops) leaves them together; a lane takes its samples from
  // step j0 on, as below. Then each lane marches the rest of its samples as march() does, and leaves on its own: no
  // lane waits any more, so no step needs the slots' bounds. Only the shuffles need the whole warp.
  int jmax = j0;
#pragma unroll
  for (int o = 16; o > 0; o >>= 1) jmax = max(jmax, __shfl_xor_sync(0xffffffffu, jmax, o));
  if (n <= 0) return;
  int j = 0;
  for (; j < jmax; j += Unroll)
    if (march_slots<M, Unroll>(p, tf, d, k0 + j - j0, j0 - j, j0 - j + n, acc, trans, sum)) return;
  // Samples k0 … k0 + (j − j0) − 1 are taken (j ≥ jmax ≥ j0).
  if constexpr (M == kFetch) {
    sum = march_fetch_only<Unroll>(p, d, k0 + j - j0, k0 + n, sum);  // added on in order, as march_slots does
  } else {
    march<Unroll>(p, tf, d, k0 + j - j0, k0 + n, acc, trans);
  }
#else
  bool done = n <= 0;
  for (int j = 0;; j += Unroll) {
    if (!done) {
      // Slot i holds the lane's sample j + i − j0 while in [0, n).
      const bool stop = march_slots<M, Unroll>(p, tf, d, k0 + j - j0, j0 - j, j0 - j + n, acc, trans, sum);
      done = stop || j + Unroll - j0 >= n;
    }
    if (__all_sync(0xffffffffu, done)) return;
  }
#endif
}

// Line order with plane tracking (RayOrder::track): the lanes of a warp advance through the planes of p.sync_axis
// together for the whole march, not only at its start, since the rays of a warp diverge (march_synced's lanes
// drift apart by up to the rays' length times their angle). Each iteration the warp finds its front (the nearest
// next sample of any lane along the axis) and each lane takes those of its next Unroll samples that track_take
// (gpu/thread_order.hpp) allows: those within Unroll of its own steps of the front, or all where the lane would
// otherwise not finish within the warp's budget (track_budget: its longest ray's iterations at full pace, an eighth
// and 2 more). Lanes whose rays do not head the job's way along the axis (p.sync_sign: rays near the planes'
// direction, where a warp holds both ways) are not tracked: they take Unroll samples every iteration. Lanes take
// their samples k0 … k0 + n − 1 in order, exactly as march() does.
template <int M, int Unroll>
__device__ __forceinline__ void march_tracked(const JobParams& p, const float4* tf, V3f d, int k0, int n,
                                              Rgba<float>& acc, float& trans, float& sum) {
  const float dn = axis_of(d, p.sync_axis);
  const bool tracked = dn * p.sync_sign > 0.f;
  const float advance = p.step * fabsf(dn);
  const float inv_advance = tracked ? 1.f / advance : 0.f;
  const float u0 = p.sync_sign * (axis_of(p.cam.eye, p.sync_axis) + static_cast<float>(k0) * p.step * dn);
  int longest = n;
#pragma unroll
  for (int o = 16; o > 0; o >>= 1) longest = max(longest, __shfl_xor_sync(0xffffffffu, longest, o));
  const int budget = track_budget(longest, Unroll);
  int s = 0;  // samples taken
  bool done = n <= 0;
  for (int it = 0;; ++it) {
    if (__all_sync(0xffffffffu, done)) return;
    const float u = done || !tracked ? 3.0e38f : u0 + static_cast<float>(s) * advance;
    float front = u;
#pragma unroll
    for (int o = 16; o > 0; o >>= 1) front = fminf(front, __shfl_xor_sync(0xffffffffu, front, o));
    int take = 0;
    if (!done) take = tracked ? track_take(u - front, inv_advance, n - s, budget - it, Unroll) : min(Unroll, n - s);
    const bool stop = march_slots<M, Unroll>(p, tf, d, k0 + s, 0, take, acc, trans, sum);
    s += take;
    done = done || stop || s >= n;
  }
}

// The pixel (x, y) of a job kernel's thread, inside the footprint or not. Sync: 0 none (shade; a thread outside has
// nothing to do), 1 march_synced (lags at the start), 2 march_tracked; these two need every lane of the warp, so a
// thread outside the footprint marches an empty ray with the others.
template <int M, int Unroll, int Sync>
__device__ __forceinline__ void shade_pixel(const JobParams& p, const float4* tf, int x, int y, bool inside) {
  if constexpr (Sync == 0) {
    if (inside) shade<M, Unroll>(p, tf, x, y);
  } else {
    int k0 = 0, k1 = 0;
    V3f d{0.f, 0.f, 1.f};
    if (inside) d = job_ray(p, x, y, k0, k1);
    Rgba<float> acc{0.f, 0.f, 0.f, 0.f};
    float trans = 1.f, sum = 0.f;
    if constexpr (Sync == 1) {
      march_synced<M, Unroll>(p, tf, d, k0, k1 - k0, acc, trans, sum);
    } else {
      march_tracked<M, Unroll>(p, tf, d, k0, k1 - k0, acc, trans, sum);
    }
    if (!inside) return;
    if constexpr (M == kFetch) {
      p.out[y * p.w + x] = make_float4(sum, 0.f, 0.f, 0.f);
    } else {
      p.out[y * p.w + x] = make_float4(acc.r, acc.g, acc.b, 1.f - trans);
    }
  }
}

// Tiles: the kernel shape's screen tiles, BX × BY threads a block; Sync 0 or 1 (RayOrder tiles-sync-B).
template <int M, int Unroll, int BX, int BY, bool Morton, int Sync>
__global__ void BRICKYARD_JOB_BOUNDS(BX* BY) job_kernel(JobParams p) {
  __shared__ float4 tf[kTfShared];
  load_tf<M>(p, tf, BX * BY);
  int tx, ty;
  thread_pixel<BX, BY, Morton>(static_cast<int>(threadIdx.x), tx, ty);
  const int x = static_cast<int>(blockIdx.x) * BX + tx;
  const int y = static_cast<int>(blockIdx.y) * BY + ty;
  shade_pixel<M, Unroll, Sync>(p, tf, x, y, x < p.w && y < p.h);
}

// Lines: 32-pixel screen lines, kLineWarps a block (RayOrder line-A, line-A-sync-B, line-A-track-B).
template <int M, int Unroll, int Sync>
__global__ void BRICKYARD_JOB_BOUNDS(32 * kLineWarps) line_kernel(JobParams p) {
  __shared__ float4 tf[kTfShared];
  load_tf<M>(p, tf, 32 * kLineWarps);
  int x, y;
  line_pixel(p.line, static_cast<int>(blockIdx.x), static_cast<int>(blockIdx.y), static_cast<int>(threadIdx.x), x, y);
  shade_pixel<M, Unroll, Sync>(p, tf, x, y, x >= 0 && x < p.w && y >= 0 && y < p.h);
}

__device__ __forceinline__ long long global_ns() {
  long long t;
  asm volatile("mov.u64 %0, %%globaltimer;" : "=l"(t));
  return t;
}

// Holds the stream until the host has queued the batch behind it (or max_ns passed, should the queue fill up).
__global__ void hold_kernel(const volatile int* flag, long long max_ns) {
  const long long start = global_ns();
  while (*flag == 0 && global_ns() - start < max_ns) __nanosleep(500);
}

__global__ void blend_kernel(float4* image, int image_w, const float4* sub, int w, int h, int x0, int y0) {
  const int x = blockIdx.x * blockDim.x + threadIdx.x;
  const int y = blockIdx.y * blockDim.y + threadIdx.y;
  if (x >= w || y >= h) return;
  float4& dst = image[(y0 + y) * image_w + (x0 + x)];
  const float4 s = sub[y * w + x];
  Rgba<float> front{dst.x, dst.y, dst.z, dst.w};
  blend_under(front, Rgba<float>{s.x, s.y, s.z, s.w});
  dst = make_float4(front.r, front.g, front.b, front.a);
}

__global__ void sweep_kernel(cudaTextureObject_t tex, int nx, int ny, int nz, int z_chunk, float z_offset, float* out) {
  const int x = blockIdx.x * blockDim.x + threadIdx.x;
  const int y = blockIdx.y * blockDim.y + threadIdx.y;
  if (x >= nx || y >= ny) return;
  const int z0 = static_cast<int>(blockIdx.z) * z_chunk;
  const int z1 = min(nz, z0 + z_chunk);
  const float u = static_cast<float>(x) + 0.37f, v = static_cast<float>(y) + 0.71f;
  float sum = 0;
#pragma unroll 8
  for (int z = z0; z < z1; ++z) sum += tex3D<float>(tex, u, v, static_cast<float>(z) + z_offset);
  out[(static_cast<std::size_t>(blockIdx.z) * ny + y) * nx + x] = sum;
}

template <class T>
__device__ __forceinline__ T quantize(double v);
template <>
__device__ __forceinline__ std::uint8_t quantize<std::uint8_t>(double v) {
  return gen::to_unorm8(v);
}
template <>
__device__ __forceinline__ std::uint16_t quantize<std::uint16_t>(double v) {
  return gen::to_unorm16(v);
}
template <>
__device__ __forceinline__ float quantize<float>(double v) {
  return static_cast<float>(v);
}

// One ghosted brick: voxel (ix, iy, iz) of the n-sized block starting at `origin` (which may lie outside the volume:
// indices are clamped to its border, as the CPU's extract_brick does).
template <class T>
__global__ void generate_kernel(T* out, gen::Kind kind, std::uint64_t seed, long long ox, long long oy, long long oz,
                                int nx, int ny, int nz, long long vx, long long vy, long long vz) {
  const long long total = static_cast<long long>(nx) * ny * nz;
  for (long long idx = blockIdx.x * static_cast<long long>(blockDim.x) + threadIdx.x; idx < total;
       idx += static_cast<long long>(gridDim.x) * blockDim.x) {
    const long long ix = idx % nx, iy = (idx / nx) % ny, iz = idx / (static_cast<long long>(nx) * ny);
    const auto clampi = [](long long i, long long n) { return i < 0 ? 0 : (i >= n ? n - 1 : i); };
    const long long i = clampi(ox + ix, vx), j = clampi(oy + iy, vy), k = clampi(oz + iz, vz);
    out[idx] = quantize<T>(gen::voxel_value(kind, seed, i, j, k, vx, vy, vz));
  }
}

cudaChannelFormatDesc channel(VoxelType t) {
  switch (t) {
    case VoxelType::uint8:
      return cudaCreateChannelDesc<unsigned char>();
    case VoxelType::uint16:
      return cudaCreateChannelDesc<unsigned short>();
    case VoxelType::float32:
      return cudaCreateChannelDesc<float>();
  }
  return {};
}

cudaExtent ghosted_extent(const VoxelBox& b) {
  return make_cudaExtent(static_cast<std::size_t>(b.extent(0) + 2), static_cast<std::size_t>(b.extent(1) + 2),
                         static_cast<std::size_t>(b.extent(2) + 2));
}

}  // namespace

struct Raycaster::Impl {
  explicit Impl(const BrickGrid& g, VoxelType t) : grid(g), type(t) {}

  BrickGrid grid;
  VoxelType type;
  std::vector<cuda::Texture3D> textures;
  std::vector<std::uint8_t> held;  // per brick: 0 where its texture is a placeholder (empty: every brick held)
  cuda::DeviceBuffer<float4> tf;
  RenderSettings settings;
  int unroll{4};
  std::size_t shape{0};  // index into kKernelShapes
  RayOrder order;
  cuda::Stream stream;
  cuda::DeviceBuffer<float4> scratch;
  cuda::DeviceBuffer<float4> image;
  cuda::DeviceBuffer<unsigned long long> counters;
  cuda::DeviceBuffer<float> sweep_out;
  std::vector<cuda::Event> events;
  cuda::MappedHost<int> flag;

  // Marks the listed bricks held, and every other brick `others` (0: its texture is a placeholder).
  void hold(std::span<const BrickId> bricks) {
    held.assign(static_cast<std::size_t>(grid.brick_count()), 0);
    for (const BrickId b : bricks) {
      if (b.value() < 0 || b.value() >= grid.brick_count()) {
        throw std::invalid_argument("Raycaster: brick " + std::to_string(b.value()) + " is not in the grid");
      }
      held[b.index()] = 1;
    }
  }

  // The next brick's texture, one voxel: a brick not held here.
  void add_placeholder() { textures.emplace_back(channel(type), make_cudaExtent(1, 1, 1), type != VoxelType::float32); }

  // The next brick's texture from its ghosted voxels on the host (extract_brick_bytes' layout), uploaded and
  // waited for.
  void upload_host_brick(const VoxelBox& box, const std::vector<std::uint8_t>& bytes) {
    const cudaExtent ext = ghosted_extent(box);
    textures.emplace_back(channel(type), ext, type != VoxelType::float32);
    cudaMemcpy3DParms copy{};
    copy.srcPtr = make_cudaPitchedPtr(const_cast<std::uint8_t*>(bytes.data()),
                                      ext.width * static_cast<std::size_t>(voxel_bytes(type)), ext.width, ext.height);
    copy.dstArray = textures.back().array();
    copy.extent = ext;
    copy.kind = cudaMemcpyHostToDevice;
    BRICKYARD_CUDA(cudaMemcpy3DAsync(&copy, stream.get()));
    BRICKYARD_CUDA(cudaStreamSynchronize(stream.get()));  // before `bytes` goes
  }

  void upload_settings(const RenderSettings& s) {
    static_assert(sizeof(TfEntry) == sizeof(float4));
    const auto& table = kernel_table(s.tf);
    tf.reserve(table.size());
    // On our stream and waited for: the kernels run on a non-blocking stream, which the legacy default stream of a
    // plain cudaMemcpy would not order against.
    BRICKYARD_CUDA(
        cudaMemcpyAsync(tf.get(), table.data(), sizeof(float4) * table.size(), cudaMemcpyHostToDevice, stream.get()));
    BRICKYARD_CUDA(cudaStreamSynchronize(stream.get()));
    settings = s;
  }

  JobParams params(const Camera& cam, const JobSpec& job, ScreenRect rect, float4* out) const {
    if (job.brick.value() < 0 || job.brick.value() >= grid.brick_count()) {
      throw std::invalid_argument("Raycaster: brick " + std::to_string(job.brick.value()) + " is not in the grid");
    }
    if (!held.empty() && held[job.brick.index()] == 0) {
      throw std::invalid_argument("Raycaster: brick " + std::to_string(job.brick.value()) + " is not held here");
    }
    const VoxelBox brick = grid.voxels(job.brick);
    for (int a = 0; a < 3; ++a) {
      if (job.box.lo[a] < brick.lo[a] || job.box.hi[a] > brick.hi[a] || job.box.lo[a] >= job.box.hi[a]) {
        throw std::invalid_argument("Raycaster: the job box is empty or leaves brick " +
                                    std::to_string(job.brick.value()) + " on axis " + std::to_string(a));
      }
    }
    const auto f = [](std::int64_t v) { return static_cast<float>(v); };
    JobParams p{};
    p.tex = textures[job.brick.index()].object();
    p.out = out;
    p.w = std::max(rect.x1 - rect.x0, 0);
    p.h = std::max(rect.y1 - rect.y0, 0);
    p.x0 = rect.x0;
    p.y0 = rect.y0;
    p.cam = to_ray_camera<float>(cam);
    p.lo = {f(job.box.lo[0]), f(job.box.lo[1]), f(job.box.lo[2])};
    p.hi = {f(job.box.hi[0]), f(job.box.hi[1]), f(job.box.hi[2])};
    p.origin_tex = p.cam.eye - V3f{f(brick.lo[0] - 1), f(brick.lo[1] - 1), f(brick.lo[2] - 1)};
    p.step = static_cast<float>(settings.step);
    p.inv_step = 1.0f / p.step;
    p.t_stop = ert_transmittance(settings);
    p.tf = tf.get();
    p.sync_axis = order.sync_axis;
    if (order.line_axis >= 0) {
      const V3f centre = (p.lo + p.hi) * 0.5f;
      int line = order.line_axis;
      if (line == kAutoLine) {
        line = auto_line_axis(p.cam.eye, centre);
        p.sync_axis = kAutoSyncAxis;
      }
      p.line = axis_line_layout(p.cam, centre, line);
      if (p.sync_axis >= 0) p.sync_sign = march_sign(p.cam.eye, centre, p.sync_axis);
    }
    return p;
  }

  template <int M, int Unroll, std::size_t S, int Sync>
  void launch_with(const JobParams& p) {
    constexpr KernelShape kS = kKernelShapes[S];
    const dim3 blocks(static_cast<unsigned>(std::max(1, (p.w + kS.block_x - 1) / kS.block_x)),
                      static_cast<unsigned>(std::max(1, (p.h + kS.block_y - 1) / kS.block_y)));
    job_kernel<M, Unroll, kS.block_x, kS.block_y, kS.morton, Sync>
        <<<blocks, static_cast<unsigned>(kS.block_x * kS.block_y), 0, stream.get()>>>(p);
  }

  // f(std::integral_constant<int, U>{}) for the set unroll U.
  template <class F>
  void with_unroll(F&& f) const {
    switch (unroll) {
      case 1:
        f(std::integral_constant<int, 1>{});
        break;
      case 2:
        f(std::integral_constant<int, 2>{});
        break;
      case 4:
        f(std::integral_constant<int, 4>{});
        break;
      default:
        f(std::integral_constant<int, 8>{});
        break;
    }
  }

  template <int M, std::size_t S>
  void launch_shape(const JobParams& p) {
    with_unroll([&](auto u) {
      if (p.sync_axis < 0) {
        launch_with<M, decltype(u)::value, S, 0>(p);
      } else {
        launch_with<M, decltype(u)::value, S, 1>(p);
      }
    });
  }

  template <int M, std::size_t... S>
  void launch_any(const JobParams& p, std::index_sequence<S...> /*shapes*/) {
    ((shape == S ? launch_shape<M, S>(p) : void()), ...);
  }

  template <int M, int Unroll, int Sync>
  void launch_line_with(const JobParams& p) {
    int along = 1, across = 1;
    line_blocks(p.line, p.w, p.h, along, across);
    line_kernel<M, Unroll, Sync>
        <<<dim3(static_cast<unsigned>(along), static_cast<unsigned>(across)), 32 * kLineWarps, 0, stream.get()>>>(p);
  }

  template <int M, int Sync>
  void launch_line(const JobParams& p) {
    with_unroll([&](auto u) { launch_line_with<M, decltype(u)::value, Sync>(p); });
  }

  template <int M>
  void launch(const JobParams& p) {
    if constexpr (M == kCount) {
      launch_with<kCount, 1, 0, 0>(p);  // counting does not depend on the shape
    } else if (order.line_axis >= 0) {
      if (p.sync_axis < 0) {
        launch_line<M, 0>(p);
      } else if (order.track) {
        launch_line<M, 2>(p);
      } else {
        launch_line<M, 1>(p);
      }
    } else {
      launch_any<M>(p, std::make_index_sequence<std::size(kKernelShapes)>{});
    }
    BRICKYARD_CUDA_LAUNCHED(M != kCount && order.line_axis >= 0 ? "line_kernel" : "job_kernel");
  }

  void launch_mode(KernelMode mode, const JobParams& p) {
    if (mode == KernelMode::render) {
      launch<kRender>(p);
    } else {
      launch<kFetch>(p);
    }
  }

  std::size_t max_pixels(const Camera& cam, std::span<const JobSpec> jobs, std::vector<ScreenRect>& rects) const {
    rects.clear();
    std::size_t m = 1;
    for (const JobSpec& j : jobs) {
      rects.push_back(screen_footprint(cam, to_world(j.box)));
      m = std::max<std::size_t>(m, static_cast<std::size_t>(rects.back().pixels()));
    }
    return m;
  }
};

namespace {
std::vector<BrickId> every_brick(const BrickGrid& grid) {
  std::vector<BrickId> all;
  all.reserve(static_cast<std::size_t>(grid.brick_count()));
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) all.emplace_back(b);
  return all;
}
}  // namespace

Raycaster::Raycaster(const BrickGrid& grid, const ProceduralSpec& spec, VoxelType type)
    : Raycaster(grid, spec, type, every_brick(grid)) {
  impl_->held.clear();  // every brick: no job is refused
}

Raycaster::Raycaster(const BrickGrid& grid, const ProceduralSpec& spec, VoxelType type, std::span<const BrickId> bricks)
    : impl_(std::make_unique<Impl>(grid, type)) {
  const int vb = voxel_bytes(type);
  const bool normalized = type != VoxelType::float32;
  const Extent3 vol = grid.volume();
  impl_->hold(bricks);
  cuda::DeviceBuffer<std::uint8_t> staging;
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    if (impl_->held[static_cast<std::size_t>(b)] == 0) {
      impl_->add_placeholder();
      continue;
    }
    const VoxelBox box = grid.voxels(BrickId(b));
    const cudaExtent ext = ghosted_extent(box);
    impl_->textures.emplace_back(channel(type), ext, normalized);
    const std::size_t count = ext.width * ext.height * ext.depth;
    staging.reserve(count * static_cast<std::size_t>(vb));
    const gen::Kind kind = spec.kind == ProceduralKind::shells ? gen::Kind::shells : gen::Kind::marschner_lobb;
    const auto nx = static_cast<int>(ext.width), ny = static_cast<int>(ext.height), nz = static_cast<int>(ext.depth);
    const unsigned blocks = static_cast<unsigned>(std::min<std::size_t>((count + 255) / 256, 65536));
    const auto go = [&](auto* out) {
      generate_kernel<<<blocks, 256, 0, impl_->stream.get()>>>(out, kind, spec.seed, box.lo[0] - 1, box.lo[1] - 1,
                                                               box.lo[2] - 1, nx, ny, nz, vol.x, vol.y, vol.z);
    };
    switch (type) {
      case VoxelType::uint8:
        go(staging.get());
        break;
      case VoxelType::uint16:
        go(reinterpret_cast<std::uint16_t*>(staging.get()));
        break;
      case VoxelType::float32:
        go(reinterpret_cast<float*>(staging.get()));
        break;
    }
    BRICKYARD_CUDA_LAUNCHED("generate_kernel");
    cudaMemcpy3DParms copy{};
    copy.srcPtr = make_cudaPitchedPtr(staging.get(), ext.width * static_cast<std::size_t>(vb), ext.width, ext.height);
    copy.dstArray = impl_->textures.back().array();
    copy.extent = ext;
    copy.kind = cudaMemcpyDeviceToDevice;
    BRICKYARD_CUDA(cudaMemcpy3DAsync(&copy, impl_->stream.get()));
  }
  BRICKYARD_CUDA(cudaStreamSynchronize(impl_->stream.get()));
  impl_->upload_settings(RenderSettings{});
}

Raycaster::Raycaster(const BrickGrid& grid, const HostVolume& volume)
    : impl_(std::make_unique<Impl>(grid, volume.type)) {
  if (!(grid.volume() == volume.extent)) {
    throw std::invalid_argument("Raycaster: the brick grid's volume is not the volume's extent");
  }
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    const VoxelBox box = grid.voxels(BrickId(b));
    impl_->upload_host_brick(box, extract_brick_bytes(volume, box));
  }
  impl_->upload_settings(RenderSettings{});
}

Raycaster::Raycaster(const BrickGrid& grid, const VolumeFile& file, std::span<const BrickId> bricks)
    : impl_(std::make_unique<Impl>(grid, file.type)) {
  if (!(grid.volume() == file.extent)) {
    throw std::invalid_argument("Raycaster: the brick grid's volume is not the extent of " + file.path);
  }
  impl_->hold(bricks);
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    if (impl_->held[static_cast<std::size_t>(b)] == 0) {
      impl_->add_placeholder();
      continue;
    }
    const VoxelBox box = grid.voxels(BrickId(b));
    impl_->upload_host_brick(box, read_brick_bytes(file, box));
  }
  impl_->upload_settings(RenderSettings{});
}

Raycaster::~Raycaster() = default;
Raycaster::Raycaster(Raycaster&&) noexcept = default;
Raycaster& Raycaster::operator=(Raycaster&&) noexcept = default;

void Raycaster::set_settings(const RenderSettings& settings) {
  if (!(settings.step > 0)) throw std::invalid_argument("Raycaster: step must be > 0");
  impl_->upload_settings(settings);
}

void Raycaster::set_unroll(int samples) {
  if (samples != 1 && samples != 2 && samples != 4 && samples != 8) {
    throw std::invalid_argument("Raycaster: unroll must be 1, 2, 4 or 8, got " + std::to_string(samples));
  }
  impl_->unroll = samples;
}

void Raycaster::set_kernel_shape(const KernelShape& shape) {
  const auto it = std::find(std::begin(kKernelShapes), std::end(kKernelShapes), shape);
  if (it == std::end(kKernelShapes)) {
    throw std::invalid_argument("Raycaster: kernel shape " + to_string(shape) + " is not compiled");
  }
  impl_->shape = static_cast<std::size_t>(it - std::begin(kKernelShapes));
}

void Raycaster::set_ray_order(const RayOrder& order) {
  check_ray_order(order);
  impl_->order = order;
}

std::vector<SubImage> Raycaster::render_jobs(const Camera& cam, std::span<const JobSpec> jobs, KernelMode mode) {
  static_assert(sizeof(Pixel) == sizeof(float4));
  Impl& m = *impl_;
  std::vector<ScreenRect> rects;
  m.scratch.reserve(m.max_pixels(cam, jobs, rects));
  std::vector<SubImage> out;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const JobParams p = m.params(cam, jobs[i], rects[i], m.scratch.get());
    m.launch_mode(mode, p);
    SubImage sub{rects[i], std::vector<Pixel>(static_cast<std::size_t>(p.w) * p.h)};
    BRICKYARD_CUDA(cudaMemcpyAsync(sub.pixels.data(), m.scratch.get(), sizeof(float4) * sub.pixels.size(),
                                   cudaMemcpyDeviceToHost, m.stream.get()));
    BRICKYARD_CUDA(cudaStreamSynchronize(m.stream.get()));
    out.push_back(std::move(sub));
  }
  return out;
}

Image Raycaster::render_frame(const Camera& cam, std::span<const JobSpec> jobs) {
  Impl& m = *impl_;
  std::vector<ScreenRect> rects;
  m.scratch.reserve(m.max_pixels(cam, jobs, rects));
  const std::size_t pixels = static_cast<std::size_t>(cam.width) * cam.height;
  m.image.reserve(pixels);
  BRICKYARD_CUDA(cudaMemsetAsync(m.image.get(), 0, sizeof(float4) * pixels, m.stream.get()));
  std::vector<VoxelBox> boxes;
  for (const JobSpec& j : jobs) boxes.push_back(j.box);
  for (const std::size_t i : visibility_order(boxes, cam.eye)) {
    const JobParams p = m.params(cam, jobs[i], rects[i], m.scratch.get());
    if (p.w == 0 || p.h == 0) continue;
    m.launch<kRender>(p);
    const dim3 block(16, 16);
    const dim3 blocks(static_cast<unsigned>((p.w + 15) / 16), static_cast<unsigned>((p.h + 15) / 16));
    blend_kernel<<<blocks, block, 0, m.stream.get()>>>(m.image.get(), cam.width, m.scratch.get(), p.w, p.h, p.x0, p.y0);
    BRICKYARD_CUDA_LAUNCHED("blend_kernel");
  }
  Image img{cam.width, cam.height, std::vector<Pixel>(pixels)};
  BRICKYARD_CUDA(cudaMemcpyAsync(img.pixels.data(), m.image.get(), sizeof(float4) * pixels, cudaMemcpyDeviceToHost,
                                 m.stream.get()));
  BRICKYARD_CUDA(cudaStreamSynchronize(m.stream.get()));
  return img;
}

void Raycaster::time_jobs(const Camera& cam, std::span<const JobSpec> jobs, std::span<float> ms_out, KernelMode mode) {
  if (ms_out.size() != jobs.size()) throw std::invalid_argument("time_jobs: one output per job expected");
  Impl& m = *impl_;
  std::vector<ScreenRect> rects;
  m.scratch.reserve(m.max_pixels(cam, jobs, rects));
  while (m.events.size() < jobs.size() + 1) m.events.emplace_back();
  std::vector<JobParams> params;
  params.reserve(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) params.push_back(m.params(cam, jobs[i], rects[i], m.scratch.get()));
  *m.flag.host() = 0;
  hold_kernel<<<1, 1, 0, m.stream.get()>>>(m.flag.device(), kHoldMaxNs);
  BRICKYARD_CUDA_LAUNCHED("hold_kernel");
  BRICKYARD_CUDA(cudaEventRecord(m.events[0].get(), m.stream.get()));
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    m.launch_mode(mode, params[i]);
    BRICKYARD_CUDA(cudaEventRecord(m.events[i + 1].get(), m.stream.get()));
    // Release the GPU once a good lead is queued: the host then stays ahead (a launch and an event cost it a few
    // microseconds, less than a job), and the stream's queue, which holds about a thousand entries, never fills
    // while the GPU is held.
    if (i + 1 == kReleaseAfterJobs) *m.flag.host() = 1;
  }
  *m.flag.host() = 1;
  BRICKYARD_CUDA(cudaEventSynchronize(m.events[jobs.size()].get()));
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    BRICKYARD_CUDA(cudaEventElapsedTime(&ms_out[i], m.events[i].get(), m.events[i + 1].get()));
  }
}

std::vector<std::int64_t> Raycaster::count_samples(const Camera& cam, std::span<const JobSpec> jobs) {
  Impl& m = *impl_;
  std::vector<ScreenRect> rects;
  m.max_pixels(cam, jobs, rects);
  m.counters.reserve(std::max<std::size_t>(jobs.size(), 1));
  BRICKYARD_CUDA(cudaMemsetAsync(m.counters.get(), 0, sizeof(unsigned long long) * jobs.size(), m.stream.get()));
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    JobParams p = m.params(cam, jobs[i], rects[i], nullptr);
    p.counter = m.counters.get() + i;
    m.launch<kCount>(p);
  }
  std::vector<unsigned long long> raw(jobs.size());
  BRICKYARD_CUDA(cudaMemcpyAsync(raw.data(), m.counters.get(), sizeof(unsigned long long) * jobs.size(),
                                 cudaMemcpyDeviceToHost, m.stream.get()));
  BRICKYARD_CUDA(cudaStreamSynchronize(m.stream.get()));
  return {raw.begin(), raw.end()};
}

std::vector<std::uint8_t> Raycaster::download_brick(BrickId b) const {
  const cuda::Texture3D& t = impl_->textures.at(b.index());
  const cudaExtent ext = t.extent();
  const auto vb = static_cast<std::size_t>(voxel_bytes(impl_->type));
  std::vector<std::uint8_t> out(ext.width * ext.height * ext.depth * vb);
  cudaMemcpy3DParms copy{};
  copy.srcArray = t.array();
  copy.dstPtr = make_cudaPitchedPtr(out.data(), ext.width * vb, ext.width, ext.height);
  copy.extent = ext;
  copy.kind = cudaMemcpyDeviceToHost;
  BRICKYARD_CUDA(cudaMemcpy3DAsync(&copy, impl_->stream.get()));
  BRICKYARD_CUDA(cudaStreamSynchronize(impl_->stream.get()));
  return out;
}

std::int64_t Raycaster::texture_bytes() const {
  std::int64_t n = 0;
  for (const cuda::Texture3D& t : impl_->textures) {
    n += static_cast<std::int64_t>(t.extent().width * t.extent().height * t.extent().depth) * voxel_bytes(impl_->type);
  }
  return n;
}

double Raycaster::fetch_sweep_gsps(int repeats, float z_offset, int z_chunk) {
  Impl& m = *impl_;
  const cuda::Texture3D& t = m.textures.front();
  const auto nx = static_cast<int>(t.extent().width), ny = static_cast<int>(t.extent().height),
             nz = static_cast<int>(t.extent().depth);
  const int chunk = z_chunk > 0 ? std::min(z_chunk, nz) : nz;
  const int chunks = (nz + chunk - 1) / chunk;
  m.sweep_out.reserve(static_cast<std::size_t>(nx) * ny * chunks);
  const dim3 block(32, 4);
  const dim3 blocks(static_cast<unsigned>((nx + 31) / 32), static_cast<unsigned>((ny + 3) / 4),
                    static_cast<unsigned>(chunks));
  cuda::Event start, stop;
  std::vector<float> ms;
  for (int r = -1; r < repeats; ++r) {
    BRICKYARD_CUDA(cudaEventRecord(start.get(), m.stream.get()));
    sweep_kernel<<<blocks, block, 0, m.stream.get()>>>(t.object(), nx, ny, nz, chunk, z_offset, m.sweep_out.get());
    BRICKYARD_CUDA_LAUNCHED("sweep_kernel");
    BRICKYARD_CUDA(cudaEventRecord(stop.get(), m.stream.get()));
    BRICKYARD_CUDA(cudaEventSynchronize(stop.get()));
    float e = 0;
    BRICKYARD_CUDA(cudaEventElapsedTime(&e, start.get(), stop.get()));
    if (r >= 0) ms.push_back(e);
  }
  std::sort(ms.begin(), ms.end());
  const double median = ms[ms.size() / 2];
  return static_cast<double>(nx) * ny * nz / (median * 1e-3) * 1e-9;
}

}  // namespace brickyard::gpu
