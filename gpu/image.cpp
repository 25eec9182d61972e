#include "gpu/image.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "core/trace.hpp"

namespace brickyard::gpu {

namespace {

void order_group(std::span<const VoxelBox> boxes, Vec3 eye, std::vector<std::size_t>& ids,
                 std::vector<std::size_t>& out) {
  if (ids.size() <= 1) {
    out.insert(out.end(), ids.begin(), ids.end());
    return;
  }
  const std::size_t n = ids.size();
  for (int axis = 0; axis < 3; ++axis) {
    std::stable_sort(ids.begin(), ids.end(),
                     [&](std::size_t a, std::size_t b) { return boxes[a].lo[axis] < boxes[b].lo[axis]; });
    // A cut between positions i − 1 and i cuts no box when every box before it ends at or below the next start.
    std::int64_t max_hi = boxes[ids[0]].hi[axis];
    std::size_t best = 0;
    for (std::size_t i = 1; i < n; ++i) {
      const std::int64_t lo = boxes[ids[i]].lo[axis];
      if (lo >= max_hi) {
        const auto dist = [n](std::size_t c) { return c > n / 2 ? c - n / 2 : n / 2 - c; };
        if (best == 0 || dist(i) < dist(best)) best = i;
      }
      max_hi = std::max(max_hi, boxes[ids[i]].hi[axis]);
    }
    if (best == 0) continue;
    const double plane = static_cast<double>(boxes[ids[best]].lo[axis]);
    std::vector<std::size_t> low(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(best));
    std::vector<std::size_t> high(ids.begin() + static_cast<std::ptrdiff_t>(best), ids.end());
    // An eye exactly on the plane sees no ray cross it, so either order is right there.
    if (eye[axis] < plane) {
      order_group(boxes, eye, low, out);
      order_group(boxes, eye, high, out);
    } else {
      order_group(boxes, eye, high, out);
      order_group(boxes, eye, low, out);
    }
    return;
  }
  throw std::invalid_argument("visibility_order: " + std::to_string(n) +
                              " boxes admit no separating axis-aligned plane (do they overlap?)");
}

void put_u32_be(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

void put_chunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
  put_u32_be(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t type_at = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  put_u32_be(out, crc32(std::span<const std::uint8_t>(out).subspan(type_at)));
}

std::uint8_t srgb8(float linear) {
  const float c = std::clamp(linear, 0.0f, 1.0f);
  const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return static_cast<std::uint8_t>(std::lround(s * 255.0f));
}

}  // namespace

std::vector<std::size_t> visibility_order(std::span<const VoxelBox> boxes, Vec3 eye) {
  std::vector<std::size_t> ids(boxes.size());
  std::iota(ids.begin(), ids.end(), std::size_t{0});
  std::vector<std::size_t> out;
  out.reserve(boxes.size());
  order_group(boxes, eye, ids, out);
  return out;
}

Image composite(int width, int height, std::span<const SubImage> subs, std::span<const std::size_t> order) {
  Image img{width, height, std::vector<Pixel>(static_cast<std::size_t>(width) * height, Pixel{0, 0, 0, 0})};
  for (const std::size_t s : order) {
    const SubImage& sub = subs[s];
    const int w = sub.rect.x1 - sub.rect.x0;
    for (int y = sub.rect.y0; y < sub.rect.y1; ++y) {
      for (int x = sub.rect.x0; x < sub.rect.x1; ++x) {
        blend_under(img.pixels[static_cast<std::size_t>(y) * width + x],
                    sub.pixels[static_cast<std::size_t>(y - sub.rect.y0) * w + (x - sub.rect.x0)]);
      }
    }
  }
  return img;
}

void write_png(const std::string& path, const Image& image, Rgba<float> background) {
  const std::size_t row = 1 + 3 * static_cast<std::size_t>(image.width);
  std::vector<std::uint8_t> raw;
  raw.reserve(row * image.height);
  for (int y = 0; y < image.height; ++y) {
    raw.push_back(0);  // filter: none
    for (int x = 0; x < image.width; ++x) {
      const Pixel& p = image.pixels[static_cast<std::size_t>(y) * image.width + x];
      const float t = 1.0f - p.a;
      raw.push_back(srgb8(p.r + t * background.r));
      raw.push_back(srgb8(p.g + t * background.g));
      raw.push_back(srgb8(p.b + t * background.b));
    }
  }
  // zlib stream of stored (uncompressed) deflate blocks, then Adler-32 of the raw data.
  std::vector<std::uint8_t> z{0x78, 0x01};
  std::size_t at = 0;
  do {
    const std::size_t len = std::min<std::size_t>(65535, raw.size() - at);
    const bool last = at + len == raw.size();
    z.push_back(last ? 1 : 0);
    z.push_back(static_cast<std::uint8_t>(len & 0xFF));
    z.push_back(static_cast<std::uint8_t>(len >> 8));
    z.push_back(static_cast<std::uint8_t>(~len & 0xFF));
    z.push_back(static_cast<std::uint8_t>((~len >> 8) & 0xFF));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(at),
             raw.begin() + static_cast<std::ptrdiff_t>(at + len));
    at += len;
  } while (at < raw.size());
  std::uint32_t a = 1, b = 0;
  for (const std::uint8_t c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put_u32_be(z, (b << 16) | a);

  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_u32_be(ihdr, static_cast<std::uint32_t>(image.width));
  put_u32_be(ihdr, static_cast<std::uint32_t>(image.height));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, adaptive filtering, no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", z);
  put_chunk(png, "IEND", {});
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  f.close();
  if (!f) throw std::runtime_error(path + ": cannot write the PNG");
}

}  // namespace brickyard::gpu
