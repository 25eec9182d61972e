#pragma once
// Numbers in validation messages: the shortest text that reads back as the same double, so 3 reads as "3" and two
// numbers that differ never print alike.
#include <charconv>
#include <string>

namespace brickyard {

inline std::string number_text(double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc() ? std::string(buffer, end) : std::to_string(v);
}

}  // namespace brickyard
