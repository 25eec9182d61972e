// The NVIDIA kernel driver's version from /proc/driver/nvidia/version's text (gpu/device_info.hpp).
#include <cctype>
#include <string>

#include "gpu/device_info.hpp"

namespace brickyard::gpu {

std::string nvidia_kernel_driver_version(const std::string& proc_text) {
  const std::string line = proc_text.substr(0, proc_text.find('\n'));
  if (line.rfind("NVRM version:", 0) != 0) return {};
  const std::string marker = "Kernel Module";
  const std::size_t at = line.find(marker);
  std::size_t i = at == std::string::npos ? line.find(':') + 1 : at + marker.size();
  // Some drivers write "Kernel Module for aarch64"; skip words until one that starts with a digit.
  while (i < line.size()) {
    while (i < line.size() && line[i] == ' ') ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ') ++j;
    const std::string word = line.substr(i, j - i);
    if (!word.empty() && std::isdigit(static_cast<unsigned char>(word[0])) != 0) {
      for (const char c : word) {
        if (std::isdigit(static_cast<unsigned char>(c)) == 0 && c != '.') return {};
      }
      return word;
    }
    i = j;
  }
  return {};
}

}  // namespace brickyard::gpu
