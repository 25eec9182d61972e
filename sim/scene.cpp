#include "sim/scene.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/number_text.hpp"
#include "sim/frame_replay.hpp"

namespace brickyard {

namespace {

struct VariantName {
  PolicyVariant variant;
  std::string_view name;
};
constexpr std::array<VariantName, 6> kVariants{{
    {PolicyVariant::standard, "standard"},
    {PolicyVariant::cluster, "cluster"},
    {PolicyVariant::no_redundancy, "no-redundancy"},
    {PolicyVariant::cluster_no_redundancy, "cluster-no-redundancy"},
    {PolicyVariant::no_split, "no-split"},
    {PolicyVariant::cluster_no_split, "cluster-no-split"},
}};

[[noreturn]] void fail(const std::string& field, const std::string& expected, const std::string& got) {
  throw std::invalid_argument(field + ": expected " + expected + ", got " + got);
}

void require(bool ok, const std::string& field, const std::string& expected, const std::string& got) {
  if (!ok) fail(field, expected, got);
}

void require_at_least(double v, double lo, const std::string& field) {
  require(std::isfinite(v) && v >= lo, field, ">= " + number_text(lo), number_text(v));
}

void require_positive(double v, const std::string& field) {
  require(std::isfinite(v) && v > 0, field, "> 0", number_text(v));
}

}  // namespace

void use_cost_model(SimConfig& config, CostModelPreset preset) {
  const CostModelSpec spec = cost_model_spec(preset);
  config.costs.model = preset;
  config.costs.coefficients = spec.coefficients;
  config.policy.r_ms = spec.r_ms;
}

PolicyVariant parse_policy_variant(std::string_view name) {
  for (const VariantName& v : kVariants) {
    if (v.name == name) return v.variant;
  }
  std::string valid;
  for (const VariantName& v : kVariants) valid += (valid.empty() ? "" : " | ") + std::string(v.name);
  throw std::invalid_argument("policy variant: expected one of " + valid + ", got \"" + std::string(name) + "\"");
}

std::string_view to_string(PolicyVariant v) {
  for (const VariantName& n : kVariants) {
    if (n.variant == v) return n.name;
  }
  return "unknown";
}

DistributionVariant distribution_of(PolicyVariant v) {
  switch (v) {
    case PolicyVariant::standard:
    case PolicyVariant::no_split:
      return DistributionVariant::standard;
    case PolicyVariant::cluster:
    case PolicyVariant::cluster_no_split:
      return DistributionVariant::cluster;
    case PolicyVariant::no_redundancy:
      return DistributionVariant::no_redundancy;
    case PolicyVariant::cluster_no_redundancy:
      return DistributionVariant::cluster_no_redundancy;
  }
  return DistributionVariant::standard;
}

bool splits_jobs(PolicyVariant v) { return v != PolicyVariant::no_split && v != PolicyVariant::cluster_no_split; }

std::vector<std::string> EffectsParams::enabled() const {
  std::vector<std::string> names{"render"};
  if (image_transfer) names.emplace_back("image_transfer");
  if (compositing) names.emplace_back("compositing");
  if (timing_broadcast) names.emplace_back("timing_broadcast");
  if (scheduler_time) names.emplace_back("scheduler_time");
  if (brick_upload) names.emplace_back("brick_upload");
  if (estimate_noise) names.emplace_back("estimate_noise");
  if (device_speeds) names.emplace_back("device_speeds");
  return names;
}

void validate_config(const SimConfig& c) {
  const SceneParams& s = c.scene;
  for (int a = 0; a < 3; ++a) {
    require(s.volume[a] >= 1, "scene.volume", "every dimension >= 1",
            std::to_string(s.volume.x) + "," + std::to_string(s.volume.y) + "," + std::to_string(s.volume.z));
  }
  require(s.voxel_bytes >= 1, "scene.voxel_bytes", ">= 1", std::to_string(s.voxel_bytes));
  require(s.brick_size >= 1, "scene.brick_size", ">= 1", std::to_string(s.brick_size));
  require(s.image_width >= 1 && s.image_height >= 1, "scene.image", "a width and height >= 1",
          std::to_string(s.image_width) + "," + std::to_string(s.image_height));
  require(std::isfinite(s.fov_y_deg) && s.fov_y_deg > 0 && s.fov_y_deg < 180, "scene.fov_deg", "a value in (0, 180)",
          number_text(s.fov_y_deg));
  require_positive(s.step, "scene.step");

  const ClusterParams& cl = c.cluster;
  require(cl.devices >= 1, "cluster.devices", ">= 1", std::to_string(cl.devices));
  const auto devices = static_cast<std::size_t>(cl.devices);
  require(cl.memory_mib.size() == 1 || cl.memory_mib.size() == devices, "cluster.memory_mib",
          "1 or " + std::to_string(cl.devices) + " values", std::to_string(cl.memory_mib.size()) + " values");
  for (std::size_t d = 0; d < cl.memory_mib.size(); ++d) {
    require(cl.memory_mib[d] >= 1, "cluster.memory_mib[" + std::to_string(d) + "]", ">= 1",
            std::to_string(cl.memory_mib[d]));
  }
  require(cl.reserve_mib >= 0, "cluster.reserve_mib", ">= 0", std::to_string(cl.reserve_mib));
  require(cl.speeds.empty() || cl.speeds.size() == devices, "cluster.speeds", std::to_string(cl.devices) + " values",
          std::to_string(cl.speeds.size()));
  for (std::size_t d = 0; d < cl.speeds.size(); ++d) {
    require_positive(cl.speeds[d], "cluster.speeds[" + std::to_string(d) + "]");
  }
  // Room for at least one brick on every device (the largest brick decides, as it does for the capacities).
  const std::int64_t brick_bytes = BrickGrid(s.volume, s.brick_size).max_device_bytes(s.voxel_bytes);
  for (std::size_t d = 0; d < cl.memory_mib.size(); ++d) {
    const std::string field =
        cl.memory_mib.size() == 1 ? "cluster.memory_mib" : "cluster.memory_mib[" + std::to_string(d) + "]";
    require(mib(cl.memory_mib[d]) - mib(cl.reserve_mib) >= brick_bytes, field,
            "room for one brick of " + std::to_string(brick_bytes) +
                " bytes after cluster.reserve_mib = " + std::to_string(cl.reserve_mib) + " MiB",
            std::to_string(cl.memory_mib[d]) + " MiB");
  }
  validate_network(cl.network);
  if (cl.network.model == NetworkModel::simgrid) require_frame_replayer();

  const PolicyParams& p = c.policy;
  require_at_least(p.r_ms, 0, "policy.r_ms");
  require(p.limits.max_depth >= 0 && p.limits.max_depth <= 48, "policy.max_depth", "a value in [0, 48]",
          std::to_string(p.limits.max_depth));
  require(p.limits.min_edge >= 1, "policy.min_edge", ">= 1", std::to_string(p.limits.min_edge));
  require(p.equalizer_damping >= 0 && p.equalizer_damping <= 1, "policy.equalizer_damping", "a value in [0, 1]",
          number_text(p.equalizer_damping));

  require(c.camera.frames >= 1, "camera.frames", ">= 1", std::to_string(c.camera.frames));
  require(c.camera.candidates >= 1, "camera.candidates", ">= 1", std::to_string(c.camera.candidates));
  // The eye must fit outside the volume: farther than half the diagonal from its centre.
  require(std::isfinite(c.camera.max_distance) && c.camera.max_distance > 0.5, "camera.max_distance", "> 0.5",
          number_text(c.camera.max_distance));
  require_positive(c.camera.max_step, "camera.max_step");

  const CostParams& k = c.costs;
  require(k.source != CostSourceKind::trace || !k.trace_path.empty(), "costs.trace",
          "a trace file for costs.source = trace", "\"\"");
  require_at_least(k.coefficients.alpha, 0, "costs.alpha");
  require_at_least(k.coefficients.beta, 0, "costs.beta");
  require_at_least(k.coefficients.gamma, 0, "costs.gamma");
  require_at_least(k.coefficients.delta, 0, "costs.delta");
  require(k.coefficients.delta == 0 || k.source == CostSourceKind::closed_form || k.source == CostSourceKind::content,
          "costs.delta", "0 unless costs.source is closed_form or content (the others count no longest ray)",
          number_text(k.coefficients.delta));
  require(k.subsample >= 1, "costs.subsample", ">= 1", std::to_string(k.subsample));
  require(k.cell >= 1, "costs.cell", ">= 1", std::to_string(k.cell));
  require(k.cell_samples >= 1 && k.cell_samples <= k.cell, "costs.cell_samples",
          "a value in [1, costs.cell = " + std::to_string(k.cell) + "]", std::to_string(k.cell_samples));
  require(k.source != CostSourceKind::content || k.content != nullptr, "costs.trace",
          "a trace whose header describes the volume for costs.source = content", "none");

  const EffectsParams& e = c.effects;
  if (e.image_transfer) {
    require(e.image_transfer->bytes_per_pixel >= 0, "effects.image_transfer.bytes_per_pixel", ">= 0",
            std::to_string(e.image_transfer->bytes_per_pixel));
    require(e.image_transfer->compositor >= 0 && e.image_transfer->compositor < cl.devices,
            "effects.image_transfer.compositor", "a device id in [0, " + std::to_string(cl.devices) + ")",
            std::to_string(e.image_transfer->compositor));
    require(e.image_transfer->compositors >= 1 && e.image_transfer->compositors <= cl.devices,
            "effects.image_transfer.compositors", "a count in [1, " + std::to_string(cl.devices) + "]",
            std::to_string(e.image_transfer->compositors));
  }
  if (e.compositing) require_at_least(e.compositing->ns_per_pixel_layer, 0, "effects.compositing.ns_per_pixel_layer");
  if (e.timing_broadcast) {
    require(e.timing_broadcast->bytes_per_job >= 0, "effects.timing_broadcast.bytes_per_job", ">= 0",
            std::to_string(e.timing_broadcast->bytes_per_job));
  }
  if (e.scheduler_time) require_at_least(e.scheduler_time->ns_per_job, 0, "effects.scheduler_time.ns_per_job");
  if (e.brick_upload) require_at_least(e.brick_upload->constant_ms, 0, "effects.brick_upload.constant_ms");
  if (e.estimate_noise) require_at_least(e.estimate_noise->relative_sigma, 0, "effects.estimate_noise.relative_sigma");
  // Estimate noise perturbs the paper's job estimates; the baselines estimate nothing of that kind.
  require(!e.estimate_noise || p.baseline == BaselineKind::none, "effects",
          "no estimate_noise with policy.baseline " + std::string(to_string(p.baseline)), "estimate_noise");
}

}  // namespace brickyard
