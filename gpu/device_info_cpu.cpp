#include "gpu/device_info.hpp"

#if !BRICKYARD_HAVE_CUDA
namespace brickyard::gpu {

DeviceInfo query_device() {
  DeviceInfo info;
  info.why_unavailable = "built without CUDA (BRICKYARD_CUDA=OFF)";
  return info;
}

DeviceInfo select_device(int) { return query_device(); }

}  // namespace brickyard::gpu
#endif
