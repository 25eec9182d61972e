// Fuzzes the JOBS loader of `brickyard schedule --input JOBS.json` end to end (greedy, then improved with an
// upload cost), through the command itself: every outcome must be a schedule or an input error.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "experiments/commands.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (std::freopen("/dev/null", "w", stdout) == nullptr) return 1;  // the schedules themselves are not looked at
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string path = brickyard::fuzz::write_file("jobs.json", data, size);
  const char* runs[][8] = {
      {"schedule", "--input", path.c_str(), "--json", nullptr},
      {"schedule", "--input", path.c_str(), "--scheduler", "improved", "--allow-upload", "2.5", nullptr}};
  for (auto& argv : runs) {
    int argc = 0;
    while (argv[argc] != nullptr) ++argc;
    brickyard::fuzz::expect_only_input_errors([&] { (void)brickyard::cmd_schedule(argc, const_cast<char**>(argv)); });
  }
  return 0;
}
