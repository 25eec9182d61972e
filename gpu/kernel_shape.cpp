// Names of the job kernels' thread shapes (gpu/raycaster.hpp), for the command line and the speed benchmark.
#include <stdexcept>
#include <string>

#include "gpu/raycaster.hpp"

namespace brickyard::gpu {

std::string to_string(const KernelShape& s) {
  return std::to_string(s.block_x) + "x" + std::to_string(s.block_y) + (s.morton ? "-morton" : "");
}

KernelShape parse_kernel_shape(const std::string& name) {
  std::string known;
  for (const KernelShape& s : kKernelShapes) {
    if (to_string(s) == name) return s;
    known += (known.empty() ? "" : ", ") + to_string(s);
  }
  throw std::invalid_argument("expected one of " + known + ", got '" + name + "'");
}

}  // namespace brickyard::gpu
