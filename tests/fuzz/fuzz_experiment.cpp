// Fuzzes the experiment loader: an experiment file's JSON text, then, after a line "#set", one --set option per
// line, applied in order; the points are expanded and every configuration validated (nothing is simulated).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "experiments/config.hpp"
#include "experiments/json_input.hpp"
#include "sim/scene.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t marker = input.find("\n#set\n");
  const std::string json = input.substr(0, marker);
  brickyard::fuzz::expect_only_input_errors([&] {
    brickyard::Experiment e = brickyard::parse_experiment(brickyard::parse_json_text(json, "fuzz.json"), "fuzz.json",
                                                          brickyard::fuzz::scratch_dir());
    if (marker != std::string::npos) {
      std::string_view rest = std::string_view(input).substr(marker + 6);
      while (!rest.empty()) {
        const std::size_t eol = rest.find('\n');
        const std::string_view line = rest.substr(0, eol);
        brickyard::apply_set(e, brickyard::parse_set_option(line));
        if (eol == std::string_view::npos) break;
        rest.remove_prefix(eol + 1);
      }
    }
    for (const brickyard::Point& p : brickyard::expand_points(e)) brickyard::validate_config(p.config);
  });
  return 0;
}
