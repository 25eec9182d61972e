#include "experiments/content_volume.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "core/number_text.hpp"
#include "gpu/transfer_function.hpp"
#include "gpu/volume.hpp"
#include "gpu/volume_gen.hpp"

namespace brickyard {

namespace {

// The value of voxel (i, j, k) as the texture reads it: quantised to the voxel type, normalised.
double quantised(double v, int voxel_bytes) {
  if (voxel_bytes == 1) return gpu::gen::to_unorm8(v) / 255.0;
  if (voxel_bytes == 2) return gpu::gen::to_unorm16(v) / 65535.0;
  return static_cast<double>(static_cast<float>(v));
}

// "... ert 0.99; ..." in the renderer line: the opacity; 1 (none) when the line does not name one.
double ert_of(const std::string& renderer) {
  const auto at = renderer.find("ert ");
  if (at == std::string::npos) return 1.0;
  char* end = nullptr;
  const double v = std::strtod(renderer.c_str() + at + 4, &end);
  if (end == renderer.c_str() + at + 4 || !(v > 0 && v <= 1)) {
    throw std::invalid_argument("renderer: expected \"ert OPACITY\" with an opacity in (0, 1], got \"" + renderer +
                                "\"");
  }
  return v;
}

}  // namespace

std::shared_ptr<const ContentVolume> content_volume(const TraceHeader& h, double step) {
  auto v = std::make_shared<ContentVolume>();
  v->extent = h.volume;
  const std::string& src = h.volume_source;
  const int bytes = h.voxel_bytes;
  if (src.rfind("synthetic:", 0) == 0) {
    const auto space = src.find(" seed=");
    if (space == std::string::npos) {
      throw std::invalid_argument("volume_source: expected \"synthetic:KIND seed=N\", got \"" + src + "\"");
    }
    gpu::ProceduralKind kind{};
    try {
      kind = gpu::parse_procedural_kind(src.substr(10, space - 10));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("volume_source: " + std::string(e.what()));
    }
    char* end = nullptr;
    const std::uint64_t seed = std::strtoull(src.c_str() + space + 6, &end, 10);
    if (end == src.c_str() + space + 6 || *end != '\0') {
      throw std::invalid_argument("volume_source: expected an integer seed, got \"" + src + "\"");
    }
    const auto gen_kind = kind == gpu::ProceduralKind::shells ? gpu::gen::Kind::shells : gpu::gen::Kind::marschner_lobb;
    const Extent3 e = h.volume;
    v->value = [gen_kind, seed, e, bytes](std::int64_t i, std::int64_t j, std::int64_t k) {
      return quantised(gpu::gen::voxel_value(gen_kind, seed, i, j, k, e.x, e.y, e.z), bytes);
    };
  } else if (src.rfind("file:", 0) == 0) {
    auto volume = std::make_shared<const gpu::HostVolume>(gpu::read_volume(src.substr(5)));
    if (!(volume->extent == h.volume)) {
      throw std::invalid_argument("volume_source: the file " + src.substr(5) + " is not of the trace's volume size");
    }
    v->value = [volume](std::int64_t i, std::int64_t j, std::int64_t k) {
      return static_cast<double>(volume->normalized(i, j, k));
    };
  } else {
    throw std::invalid_argument("volume_source: expected \"synthetic:KIND seed=N\" or \"file:PATH\", got \"" + src +
                                "\"");
  }
  const std::string& tf_text = h.transfer_function;
  const std::string tf_name = tf_text.substr(0, tf_text.find(':'));
  gpu::TransferFunction tf;
  try {
    tf = gpu::make_transfer_function(tf_name, step);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("transfer_function: " + std::string(e.what()));
  }
  for (const gpu::TfEntry& entry : tf.table) v->opacity.push_back(entry.w);
  v->ert_opacity = ert_of(h.renderer);
  v->key = src + " | " + tf_name + " step " + number_text(step) + " | ert " + number_text(v->ert_opacity) +
           " | voxel bytes " + std::to_string(bytes);
  return v;
}

}  // namespace brickyard
