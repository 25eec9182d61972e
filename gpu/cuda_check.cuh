#pragma once
// CUDA error handling and RAII owners of device resources, for the .cu files only (nothing outside gpu/*.cu sees a
// CUDA type). A failing call throws std::runtime_error("cudaMalloc3DArray: cudaErrorMemoryAllocation").
#include <cuda_runtime.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

namespace brickyard::gpu::cuda {

inline void check(cudaError_t err, const char* call) {
  if (err != cudaSuccess) {
    cudaGetLastError();  // clear a non-sticky error so the next call does not report it again
    throw std::runtime_error(std::string(call) + ": " + cudaGetErrorName(err));
  }
}

// The function name of the call, e.g. BRICKYARD_CUDA(cudaMalloc(&p, n)) reports "cudaMalloc".
#define BRICKYARD_CUDA_NAME(call) std::string(#call).substr(0, std::string(#call).find('(')).c_str()
#define BRICKYARD_CUDA(call) ::brickyard::gpu::cuda::check((call), BRICKYARD_CUDA_NAME(call))
// After a kernel launch: launch errors (bad configuration) are reported under the kernel's name.
#define BRICKYARD_CUDA_LAUNCHED(kernel) ::brickyard::gpu::cuda::check(cudaGetLastError(), kernel)

template <class T>
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  explicit DeviceBuffer(std::size_t count) : count_(count) {
    if (count > 0) BRICKYARD_CUDA(cudaMalloc(reinterpret_cast<void**>(&ptr_), count * sizeof(T)));
  }
  ~DeviceBuffer() {
    if (ptr_) cudaFree(ptr_);
  }
  DeviceBuffer(DeviceBuffer&& o) noexcept : ptr_(std::exchange(o.ptr_, nullptr)), count_(std::exchange(o.count_, 0)) {}
  DeviceBuffer& operator=(DeviceBuffer&& o) noexcept {
    if (this != &o) {
      if (ptr_) cudaFree(ptr_);
      ptr_ = std::exchange(o.ptr_, nullptr);
      count_ = std::exchange(o.count_, 0);
    }
    return *this;
  }
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;

  [[nodiscard]] T* get() const { return ptr_; }
  [[nodiscard]] std::size_t size() const { return count_; }
  // Grows (discarding the contents) to hold at least `count` elements.
  void reserve(std::size_t count) {
    if (count > count_) *this = DeviceBuffer(count);
  }

 private:
  T* ptr_{nullptr};
  std::size_t count_{0};
};

// Page-locked host memory mapped into the device's address space (the host-to-device start flag).
template <class T>
class MappedHost {
 public:
  MappedHost() {
    BRICKYARD_CUDA(cudaHostAlloc(reinterpret_cast<void**>(&host_), sizeof(T), cudaHostAllocMapped));
    BRICKYARD_CUDA(cudaHostGetDevicePointer(reinterpret_cast<void**>(&device_), host_, 0));
  }
  ~MappedHost() { cudaFreeHost(host_); }
  MappedHost(const MappedHost&) = delete;
  MappedHost& operator=(const MappedHost&) = delete;
  [[nodiscard]] volatile T* host() const { return host_; }
  [[nodiscard]] T* device() const { return device_; }

 private:
  T* host_{nullptr};
  T* device_{nullptr};
};

// A 3D array bound to a texture object: trilinear filtering, unnormalised coordinates, clamp addressing, integer
// voxels read as normalised floats.
class Texture3D {
 public:
  Texture3D(cudaChannelFormatDesc desc, cudaExtent extent, bool normalized_read) : extent_(extent) {
    BRICKYARD_CUDA(cudaMalloc3DArray(&array_, &desc, extent));
    cudaResourceDesc res{};
    res.resType = cudaResourceTypeArray;
    res.res.array.array = array_;
    cudaTextureDesc tex{};
    tex.addressMode[0] = tex.addressMode[1] = tex.addressMode[2] = cudaAddressModeClamp;
    tex.filterMode = cudaFilterModeLinear;
    tex.readMode = normalized_read ? cudaReadModeNormalizedFloat : cudaReadModeElementType;
    tex.normalizedCoords = 0;
    try {
      BRICKYARD_CUDA(cudaCreateTextureObject(&tex_, &res, &tex, nullptr));
    } catch (...) {
      cudaFreeArray(array_);
      throw;
    }
  }
  ~Texture3D() {
    if (tex_) cudaDestroyTextureObject(tex_);
    if (array_) cudaFreeArray(array_);
  }
  Texture3D(Texture3D&& o) noexcept
      : array_(std::exchange(o.array_, nullptr)), tex_(std::exchange(o.tex_, 0)), extent_(o.extent_) {}
  Texture3D& operator=(Texture3D&&) = delete;
  Texture3D(const Texture3D&) = delete;
  Texture3D& operator=(const Texture3D&) = delete;

  [[nodiscard]] cudaArray_t array() const { return array_; }
  [[nodiscard]] cudaTextureObject_t object() const { return tex_; }
  [[nodiscard]] cudaExtent extent() const { return extent_; }

 private:
  cudaArray_t array_{nullptr};
  cudaTextureObject_t tex_{0};
  cudaExtent extent_{};
};

class Stream {
 public:
  Stream() { BRICKYARD_CUDA(cudaStreamCreateWithFlags(&s_, cudaStreamNonBlocking)); }
  ~Stream() { cudaStreamDestroy(s_); }
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
  [[nodiscard]] cudaStream_t get() const { return s_; }

 private:
  cudaStream_t s_{nullptr};
};

class Event {
 public:
  Event() { BRICKYARD_CUDA(cudaEventCreate(&e_)); }
  ~Event() {
    if (e_) cudaEventDestroy(e_);
  }
  Event(Event&& o) noexcept : e_(std::exchange(o.e_, nullptr)) {}
  Event& operator=(Event&&) = delete;
  Event(const Event&) = delete;
  Event& operator=(const Event&) = delete;
  [[nodiscard]] cudaEvent_t get() const { return e_; }

 private:
  cudaEvent_t e_{nullptr};
};

}  // namespace brickyard::gpu::cuda
