#pragma once
#include <string_view>

namespace brickyard {
// The brickyard version (from CMake's project version), written next to every result.
std::string_view version();
}  // namespace brickyard
