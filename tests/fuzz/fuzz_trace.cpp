// Fuzzes the trace reader (core/trace): the bytes are a trace file, read as a summary and whole; then once more
// with the checksum at bytes 36..39 made right, so that mutations get past it to the sizes, boxes and costs. A trace
// that reads must also find each of its own boxes (what the simulator does first with it).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "core/trace.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

void read_all(const std::string& path) {
  brickyard::fuzz::expect_only_input_errors([&] { (void)brickyard::read_trace_summary(path); });
  brickyard::fuzz::expect_only_input_errors([&] {
    const brickyard::Trace t = brickyard::read_trace(path);
    for (const brickyard::JobBox& b : t.boxes) {
      if (!t.find(b)) std::abort();
    }
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  read_all(brickyard::fuzz::write_file("fuzz.bytrace", data, size));
  if (size >= 40) {
    std::vector<std::uint8_t> fixed(data, data + size);
    const std::uint32_t crc = brickyard::crc32(std::span<const std::uint8_t>(fixed).subspan(40));
    for (int i = 0; i < 4; ++i) fixed[36 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
    read_all(brickyard::fuzz::write_file("fuzz.bytrace", fixed.data(), fixed.size()));
  }
  return 0;
}
