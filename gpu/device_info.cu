#include <cuda_runtime.h>

#include <fstream>
#include <sstream>

#include "gpu/device_info.hpp"

namespace brickyard::gpu {

namespace {
std::string version_string(int v) { return std::to_string(v / 1000) + "." + std::to_string((v % 1000) / 10); }
}  // namespace

DeviceInfo query_device() {
  DeviceInfo info;
  int runtime = 0;
  cudaRuntimeGetVersion(&runtime);
  info.runtime_version = version_string(runtime);
  int count = 0;
  const cudaError_t err = cudaGetDeviceCount(&count);
  if (err != cudaSuccess || count == 0) {
    info.why_unavailable = err != cudaSuccess ? std::string("cudaGetDeviceCount: ") + cudaGetErrorName(err)
                                              : std::string("no CUDA device");
    cudaGetLastError();
    return info;
  }
  cudaDeviceProp prop{};
  if (cudaGetDeviceProperties(&prop, 0) != cudaSuccess) {
    info.why_unavailable = "cudaGetDeviceProperties failed";
    cudaGetLastError();
    return info;
  }
  int driver = 0;
  cudaDriverGetVersion(&driver);
  info.available = true;
  info.name = prop.name;
  std::ifstream proc("/proc/driver/nvidia/version");
  std::stringstream text;
  text << proc.rdbuf();
  const std::string kernel = nvidia_kernel_driver_version(text.str());
  const std::string cuda = "CUDA " + version_string(driver);
  info.driver_version = kernel.empty() ? cuda : kernel + " (" + cuda + ")";
  info.sm_count = prop.multiProcessorCount;
  info.compute_major = prop.major;
  info.compute_minor = prop.minor;
  return info;
}

DeviceInfo select_device(int index) {
  DeviceInfo info = query_device();
  if (!info.available) return info;
  int count = 0;
  cudaGetDeviceCount(&count);
  const int d = (index % count + count) % count;
  cudaDeviceProp prop{};
  if (cudaSetDevice(d) != cudaSuccess || cudaGetDeviceProperties(&prop, d) != cudaSuccess) {
    info.available = false;
    info.why_unavailable = "cudaSetDevice(" + std::to_string(d) + ") failed";
    cudaGetLastError();
    return info;
  }
  std::size_t free = 0, total = 0;
  if (cudaMemGetInfo(&free, &total) != cudaSuccess) cudaGetLastError();
  info.name = prop.name;
  info.sm_count = prop.multiProcessorCount;
  info.compute_major = prop.major;
  info.compute_minor = prop.minor;
  info.ordinal = d;
  info.count = count;
  info.free_bytes = static_cast<long long>(free);
  return info;
}

}  // namespace brickyard::gpu
