#pragma once
// Images: premultiplied RGBA fp32 sub-images of a job's screen footprint, their front-to-back compositing in
// visibility order, and PNG output.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/cost_model.hpp"
#include "core/vec3.hpp"
#include "gpu/ray_math.hpp"

namespace brickyard::gpu {

using Pixel = Rgba<float>;

// One job's rendering: the pixels of `rect` (row-major, rect.x1 − rect.x0 per row), premultiplied colour and
// opacity.
struct SubImage {
  ScreenRect rect;
  std::vector<Pixel> pixels;
};

struct Image {
  int width{0}, height{0};
  std::vector<Pixel> pixels;  // row-major, row 0 at the top
};

// Front-to-back visibility order of disjoint axis-aligned boxes seen from `eye`: the boxes must form a guillotine
// partition (a brick grid whose bricks are split into dyadic sub-boxes is one). Recursively, an axis-aligned plane
// that cuts no box separates them into two groups, and the group on the eye's side of the plane comes first; that
// is exact, since a ray from the eye crosses the plane at most once. Throws std::invalid_argument when no such plane
// exists (overlapping boxes).
std::vector<std::size_t> visibility_order(std::span<const VoxelBox> boxes, Vec3 eye);

// Blends the sub-images into a width × height image in the given order (front first), each under what is there.
Image composite(int width, int height, std::span<const SubImage> subs, std::span<const std::size_t> order);

// Writes an 8-bit RGB PNG: the image over `background` (linear RGB), sRGB-encoded. Our own encoder: zlib stored
// blocks, CRC-32 and Adler-32, so no image library is needed. Throws std::runtime_error when the file cannot be
// written.
void write_png(const std::string& path, const Image& image, Rgba<float> background = {0.f, 0.f, 0.f, 1.f});

}  // namespace brickyard::gpu
