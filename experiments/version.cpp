#include "experiments/version.hpp"

namespace brickyard {
std::string_view version() { return BRICKYARD_VERSION; }
}  // namespace brickyard
