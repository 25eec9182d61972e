#pragma once
// What GPU this process can use, without exposing CUDA types.
#include <string>

namespace brickyard::gpu {

struct DeviceInfo {
  bool available{false};
  std::string name;             // e.g. "NVIDIA H100 80GB HBM3"
  std::string driver_version;   // e.g. "13.0"
  std::string runtime_version;  // CUDA runtime the binary was built against
  int sm_count{0};
  int compute_major{0}, compute_minor{0};
  std::string why_unavailable;  // set when !available
};

// Never throws: a machine without a GPU (or a CPU-only build) reports available = false and why.
DeviceInfo query_device();

}  // namespace brickyard::gpu
