#pragma once
// A file or folder name in the temporary folder that no other test process uses. ctest runs every test in its own
// process, several at once, and two build trees' suites may run together: the process id keeps their files apart
// (two tests of one suite that shared a fixed name removed each other's file under `ctest -j2`).
#include <unistd.h>

#include <filesystem>
#include <string>

namespace brickyard::test {

inline std::filesystem::path unique_temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "-" + name);
}

}  // namespace brickyard::test
