#pragma once
// The content rung's volume (sim/rung_costs.hpp ContentVolume) from a trace header: its volume_source (a procedural
// generator and seed, or a raw/NRRD file), its transfer function's name and its renderer's early ray termination, so
// that the simulator integrates the very volume and transfer function the trace was measured on.
#include <memory>

#include "core/trace.hpp"
#include "sim/rung_costs.hpp"

namespace brickyard {

// A procedural volume is evaluated voxel by voxel on demand (gpu/volume_gen.hpp, quantised like the texture): nothing
// of the volume is held. A file is read whole. Throws std::invalid_argument naming the header field it cannot use.
std::shared_ptr<const ContentVolume> content_volume(const TraceHeader& header, double step);

}  // namespace brickyard
