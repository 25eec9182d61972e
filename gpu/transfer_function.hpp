#pragma once
// 1D transfer functions: named presets of control points, tabulated into kTfEntries premultiplied RGBA entries with
// the opacity corrected for the ray step (α_step = 1 − (1 − α)^step, α given per voxel of path), so the kernels pay
// nothing for opacity correction.
#include <array>
#include <string>
#include <string_view>

#include "gpu/ray_math.hpp"

namespace brickyard::gpu {

struct TfEntry {
  float x, y, z, w;  // premultiplied red, green, blue; opacity (layout of CUDA's float4)
};

struct TransferFunction {
  std::string name;
  double step{1.0};
  std::array<TfEntry, kTfEntries> table{};
};

// Presets: "ct" (made for the shells volume: faint tissue, orange skin, white bone, blue core), "ml" (a band around
// Marschner–Lobb's 0.5 level), "ramp" (grey, opacity rising with the value). Throws std::invalid_argument listing
// them for another name, or for step ≤ 0.
TransferFunction make_transfer_function(std::string_view name, double step);
// "ct: 256 entries, opacity per voxel corrected to step 1", the provenance string written into traces.
std::string describe(const TransferFunction& tf);
// The largest slope of the tabulated function over values [0, 1] in any channel: |Δentry| · (kTfEntries − 1).
double lipschitz_constant(const TransferFunction& tf);
// The table as tf_lookup_pairs reads it: per entry i the entry, then entry i + 1 − entry i (zero after the last).
std::array<TfEntry, 2 * kTfEntries> tf_pairs(const TransferFunction& tf);

}  // namespace brickyard::gpu
