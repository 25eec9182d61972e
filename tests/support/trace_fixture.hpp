#pragma once
// Hand-built traces for the sim and experiments tests: a trace of a configuration's scene and camera path whose
// costs the test writes itself, so that what a test expects follows from numbers it chose.
#include <cstdint>
#include <functional>
#include <string>

#include "core/job_tree.hpp"
#include "core/trace.hpp"
#include "sim/scene.hpp"

namespace brickyard {

// Two bricks of 64³ in 128 × 64 × 64 (66³ × 2 = 574,992 bytes each with ghost voxels), a 16² image, 3 frames, on
// `devices` devices of `memory_mib` each, replayed from a trace (costs.source trace; the test names the file).
SimConfig two_brick_trace_scene(int devices, std::int64_t memory_mib);

// The header of a trace of c's scene and camera path (its volume the scene's) over `frames` frames, with boxes down
// to max_depth under c's split limits; gpu "hand-built".
TraceHeader hand_built_header(const SimConfig& c, std::int32_t frames, int max_depth);

// A box's cost in ms in a frame.
using HandBuiltCost = std::function<float(std::int32_t frame, const JobBox& box)>;

// A trace with hand_built_header(c, frames, max_depth): per brick, ascending, every box the split rule can reach
// down to max_depth (core's reachable_boxes), each costing cost(frame, box) in every frame.
Trace hand_built_trace(const SimConfig& c, std::int32_t frames, int max_depth, const HandBuiltCost& cost);

// Writes t to the test's temporary directory as brickyard_NAME.trace; returns its path.
std::string write_test_trace(const Trace& t, const std::string& name);

}  // namespace brickyard
