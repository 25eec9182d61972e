#pragma once
// Numbers in validation messages: to_string's six decimals with trailing zeros trimmed, so 3 reads as "3".
#include <string>

namespace brickyard {

inline std::string number_text(double v) {
  std::string s = std::to_string(v);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  return s;
}

}  // namespace brickyard
