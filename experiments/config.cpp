#include "experiments/config.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

#include "core/brick_grid.hpp"
#include "core/cost_model.hpp"
#include "core/number_text.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/content_volume.hpp"
#include "experiments/render_options.hpp"
#include "sim/rung_costs.hpp"
#include "sim/simulator.hpp"

namespace brickyard {

namespace {

constexpr std::int64_t kMaxVoxels = std::int64_t{1} << 30;
constexpr std::int64_t kMaxMib = std::int64_t{1} << 40;
constexpr std::int64_t kMaxCameraSeeds = 1000;
constexpr std::uint64_t kMaxSeed = (std::uint64_t{1} << 63) - 1;

std::string join(const std::vector<std::string>& names, std::string_view separator = ", ") {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : std::string(separator)) + n;
  return out;
}

// ---- value readers shared by several keys

Extent3 read_volume(const Json& v, const JsonWhere& w) {
  const std::string expected = "a positive integer or [x, y, z] (voxels)";
  if (v.is_number()) {
    const std::int64_t n = read_int(v, w, 1, kMaxVoxels);
    return {n, n, n};
  }
  if (!v.is_array() || v.size() != 3) w.fail(expected, v);
  return {read_int(v[0], w / 0, 1, kMaxVoxels), read_int(v[1], w / 1, 1, kMaxVoxels),
          read_int(v[2], w / 2, 1, kMaxVoxels)};
}

template <class E, std::size_t N>
E read_enum(const Json& v, const JsonWhere& w, const std::array<E, N>& all) {
  std::vector<std::string> names;
  for (const E e : all) names.emplace_back(to_string(e));
  const std::string expected = "one of " + join(names);
  if (!v.is_string()) w.fail(expected, v);
  const auto it = std::find(names.begin(), names.end(), v.get<std::string>());
  if (it == names.end()) w.fail(expected, v);
  return all[static_cast<std::size_t>(it - names.begin())];
}

constexpr std::array kPolicyVariants{PolicyVariant::standard,      PolicyVariant::cluster,
                                     PolicyVariant::no_redundancy, PolicyVariant::cluster_no_redundancy,
                                     PolicyVariant::no_split,      PolicyVariant::cluster_no_split};
constexpr std::array kSchedulers{SchedulerKind::greedy, SchedulerKind::improved, SchedulerKind::exact};
constexpr std::array kBaselines{BaselineKind::none,     BaselineKind::round_robin, BaselineKind::contiguous,
                                BaselineKind::random,   BaselineKind::replicated,  BaselineKind::lpt,
                                BaselineKind::equalizer};
constexpr std::array kNetworkModels{NetworkModel::off, NetworkModel::serial, NetworkModel::fair, NetworkModel::simgrid};
constexpr std::array kNetworkFactors{NetworkFactors::none, NetworkFactors::lv08};
constexpr std::array kNetworkTopologies{NetworkTopology::star, NetworkTopology::backbone, NetworkTopology::fat_tree};

constexpr std::array<std::pair<CostSourceKind, std::string_view>, 4> kCostSources{
    {{CostSourceKind::closed_form, "closed_form"},
     {CostSourceKind::model, "model"},
     {CostSourceKind::content, "content"},
     {CostSourceKind::trace, "trace"}}};
std::string_view cost_source_name(CostSourceKind k) {
  for (const auto& [kind, name] : kCostSources) {
    if (kind == k) return name;
  }
  return "model";
}

// ---- effects: a list of names or {"name": …, parameters}

struct EffectParam {
  std::string_view name;
  void (*set)(EffectsParams&, const Json&, const JsonWhere&);
  Json (*get)(const EffectsParams&);
};

struct EffectSpec {
  std::string_view name;
  bool (*on)(const EffectsParams&);
  void (*enable)(EffectsParams&);  // with the struct's default parameters
  std::vector<EffectParam> params;
};

const std::vector<EffectSpec>& effect_specs() {
  static const std::vector<EffectSpec> specs{
      {"render", [](const EffectsParams&) { return true; }, [](EffectsParams&) {}, {}},
      {"image_transfer",
       [](const EffectsParams& e) { return e.image_transfer.has_value(); },
       [](EffectsParams& e) { e.image_transfer.emplace(); },
       {{"bytes_per_pixel",
         [](EffectsParams& e, const Json& v, const JsonWhere& w) {
           e.image_transfer->bytes_per_pixel = static_cast<int>(read_int(v, w, 1, 64));
         },
         [](const EffectsParams& e) { return Json(e.image_transfer->bytes_per_pixel); }},
        {"compositor",
         [](EffectsParams& e, const Json& v, const JsonWhere& w) {
           e.image_transfer->compositor = static_cast<int>(read_int(v, w, 0, 1 << 20));
         },
         [](const EffectsParams& e) { return Json(e.image_transfer->compositor); }},
        {"compositors",
         [](EffectsParams& e, const Json& v, const JsonWhere& w) {
           e.image_transfer->compositors = static_cast<int>(read_int(v, w, 1, 1 << 20));
         },
         [](const EffectsParams& e) { return Json(e.image_transfer->compositors); }}}},
      {"compositing",
       [](const EffectsParams& e) { return e.compositing.has_value(); },
       [](EffectsParams& e) { e.compositing.emplace(); },
       {{"ns_per_pixel_layer",
         [](EffectsParams& e, const Json& v, const JsonWhere& w) {
           e.compositing->ns_per_pixel_layer = read_number(v, w, 0.0);
         },
         [](const EffectsParams& e) { return Json(e.compositing->ns_per_pixel_layer); }}}},
      {"timing_broadcast",
       [](const EffectsParams& e) { return e.timing_broadcast.has_value(); },
       [](EffectsParams& e) { e.timing_broadcast.emplace(); },
       {{"bytes_per_job",
         [](EffectsParams& e, const Json& v, const JsonWhere& w) {
           e.timing_broadcast->bytes_per_job = static_cast<int>(read_int(v, w, 0, 1 << 20));
         },
         [](const EffectsParams& e) { return Json(e.timing_broadcast->bytes_per_job); }}}},
      {"scheduler_time",
       [](const EffectsParams& e) { return e.scheduler_time.has_value(); },
       [](EffectsParams& e) { e.scheduler_time.emplace(); },
       {{"measured",
         [](EffectsParams& e, const Json& v, const JsonWhere& w) { e.scheduler_time->measured = read_bool(v, w); },
         [](const EffectsParams& e) { return Json(e.scheduler_time->measured); }},
        {"ns_per_job",
         [](EffectsParams& e, const Json& v, const JsonWhere& w) {
           e.scheduler_time->ns_per_job = read_number(v, w, 0.0);
         },
         [](const EffectsParams& e) { return Json(e.scheduler_time->ns_per_job); }}}},
      {"brick_upload",
       [](const EffectsParams& e) { return e.brick_upload.has_value(); },
       [](EffectsParams& e) { e.brick_upload.emplace(); },
       {{"constant_ms",
         [](EffectsParams& e, const Json& v, const JsonWhere& w) {
           e.brick_upload->constant_ms = read_number(v, w, 0.0);
         },
         [](const EffectsParams& e) { return Json(e.brick_upload->constant_ms); }}}},
      {"estimate_noise",
       [](const EffectsParams& e) { return e.estimate_noise.has_value(); },
       [](EffectsParams& e) { e.estimate_noise.emplace(); },
       {{"relative_sigma",
         [](EffectsParams& e, const Json& v, const JsonWhere& w) {
           e.estimate_noise->relative_sigma = read_number(v, w, 0.0);
         },
         [](const EffectsParams& e) { return Json(e.estimate_noise->relative_sigma); }}}},
      {"device_speeds",
       [](const EffectsParams& e) { return e.device_speeds; },
       [](EffectsParams& e) { e.device_speeds = true; },
       {}},
  };
  return specs;
}

const EffectSpec* find_effect(std::string_view name) {
  for (const auto& s : effect_specs()) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

const EffectParam* find_param(const EffectSpec& spec, std::string_view name) {
  for (const auto& p : spec.params) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::vector<std::string> effect_names() {
  std::vector<std::string> names;
  for (const auto& s : effect_specs()) names.emplace_back(s.name);
  return names;
}

EffectsParams read_effects(const Json& v, const JsonWhere& w) {
  read_array(v, w);
  EffectsParams effects;
  std::set<std::string, std::less<>> seen;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Json& item = v[i];
    const JsonWhere at = w / i;
    const Json* name_value = &item;
    JsonWhere name_at = at;
    if (item.is_object()) {
      if (!item.contains("name")) at.fail_text("an effect object with a \"name\"", describe(item));
      name_value = &item["name"];
      name_at = at / "name";
    } else if (!item.is_string()) {
      at.fail("an effect name or {\"name\": NAME, parameters...}", item);
    }
    if (!name_value->is_string() || find_effect(name_value->get<std::string>()) == nullptr) {
      name_at.fail("an effect, one of " + join(effect_names()), *name_value);
    }
    const std::string name = name_value->get<std::string>();
    if (!seen.insert(name).second) name_at.fail_text("each effect listed once", "\"" + name + "\" again");
    const EffectSpec& spec = *find_effect(name);
    spec.enable(effects);
    if (!item.is_object()) continue;
    for (const auto& [key, value] : item.items()) {
      if (key == "name") continue;
      const EffectParam* param = find_param(spec, key);
      if (param == nullptr) {
        std::vector<std::string> allowed{"name"};
        for (const auto& p : spec.params) allowed.emplace_back(p.name);
        fail_unknown_key(at / key, key, allowed);
      }
      param->set(effects, value, at / key);
    }
  }
  return effects;
}

Json effects_to_json(const EffectsParams& effects) {
  Json list = Json::array();
  for (const auto& spec : effect_specs()) {
    if (spec.name == "render" || !spec.on(effects)) continue;
    Json item;
    item["name"] = spec.name;
    for (const auto& p : spec.params) item[std::string(p.name)] = p.get(effects);
    list.push_back(std::move(item));
  }
  return list;
}

// ---- the fields of a configuration, one per dotted key, in schema order

struct Field {
  std::string_view key;
  void (*set)(SimConfig&, const Json&, const JsonWhere&, const std::string& base_dir);
  Json (*get)(const SimConfig&);
};

const std::vector<Field>& fields() {
  using W = const JsonWhere&;
  using S = const std::string&;
  static const std::vector<Field> list{
      {"scene.volume", [](SimConfig& c, const Json& v, W w, S) { c.scene.volume = read_volume(v, w); },
       [](const SimConfig& c) {
         return Json{c.scene.volume.x, c.scene.volume.y, c.scene.volume.z};
       }},
      {"scene.voxel_bytes",
       [](SimConfig& c, const Json& v, W w, S) {
         const std::int64_t b = read_int(v, w, 1, 4);
         if (b == 3) w.fail("1, 2 or 4 (bytes per voxel)", v);
         c.scene.voxel_bytes = static_cast<int>(b);
       },
       [](const SimConfig& c) { return Json(c.scene.voxel_bytes); }},
      {"scene.brick_size",
       [](SimConfig& c, const Json& v, W w, S) { c.scene.brick_size = read_int(v, w, 1, kMaxVoxels); },
       [](const SimConfig& c) { return Json(c.scene.brick_size); }},
      {"scene.image",
       [](SimConfig& c, const Json& v, W w, S) {
         if (v.is_number()) {
           c.scene.image_width = c.scene.image_height = static_cast<int>(read_int(v, w, 1, 65536));
           return;
         }
         if (!v.is_array() || v.size() != 2) w.fail("[width, height] in pixels (or one number for a square)", v);
         c.scene.image_width = static_cast<int>(read_int(v[0], w / 0, 1, 65536));
         c.scene.image_height = static_cast<int>(read_int(v[1], w / 1, 1, 65536));
       },
       [](const SimConfig& c) {
         return Json{c.scene.image_width, c.scene.image_height};
       }},
      {"scene.fov_deg",
       [](SimConfig& c, const Json& v, W w, S) { c.scene.fov_y_deg = read_number(v, w, 0.0, true, 179.0); },
       [](const SimConfig& c) { return Json(c.scene.fov_y_deg); }},
      {"scene.step",
       [](SimConfig& c, const Json& v, W w, S) { c.scene.step = read_number(v, w, kMinRayStep, false, kMaxRayStep); },
       [](const SimConfig& c) { return Json(c.scene.step); }},

      {"cluster.devices",
       [](SimConfig& c, const Json& v, W w, S) { c.cluster.devices = static_cast<int>(read_int(v, w, 1, 1 << 20)); },
       [](const SimConfig& c) { return Json(c.cluster.devices); }},
      {"cluster.memory_mib",
       [](SimConfig& c, const Json& v, W w, S) {
         c.cluster.memory_mib.clear();
         if (v.is_number()) {
           c.cluster.memory_mib.push_back(read_int(v, w, 1, kMaxMib));
           return;
         }
         if (!v.is_array() || v.empty()) w.fail("MiB per device: one integer, or a list of one per device", v);
         for (std::size_t d = 0; d < v.size(); ++d) c.cluster.memory_mib.push_back(read_int(v[d], w / d, 1, kMaxMib));
       },
       [](const SimConfig& c) {
         return c.cluster.memory_mib.size() == 1 ? Json(c.cluster.memory_mib[0]) : Json(c.cluster.memory_mib);
       }},
      {"cluster.reserve_mib",
       [](SimConfig& c, const Json& v, W w, S) { c.cluster.reserve_mib = read_int(v, w, 0, kMaxMib); },
       [](const SimConfig& c) { return Json(c.cluster.reserve_mib); }},
      {"cluster.speeds",
       [](SimConfig& c, const Json& v, W w, S) {
         read_array(v, w);
         c.cluster.speeds.clear();
         for (std::size_t d = 0; d < v.size(); ++d) c.cluster.speeds.push_back(read_number(v[d], w / d, 0.0, true));
       },
       [](const SimConfig& c) { return Json(c.cluster.speeds); }},
      {"cluster.network.latency_us",
       [](SimConfig& c, const Json& v, W w, S) { c.cluster.network.latency_us = read_number(v, w, 0.0); },
       [](const SimConfig& c) { return Json(c.cluster.network.latency_us); }},
      {"cluster.network.bandwidth_gbps",
       [](SimConfig& c, const Json& v, W w, S) { c.cluster.network.bandwidth_gbps = read_number(v, w, 0.0, true); },
       [](const SimConfig& c) { return Json(c.cluster.network.bandwidth_gbps); }},
      {"cluster.network.model",
       [](SimConfig& c, const Json& v, W w, S) { c.cluster.network.model = read_enum(v, w, kNetworkModels); },
       [](const SimConfig& c) { return Json(std::string(to_string(c.cluster.network.model))); }},
      {"cluster.network.factors",
       [](SimConfig& c, const Json& v, W w, S) { c.cluster.network.factors = read_enum(v, w, kNetworkFactors); },
       [](const SimConfig& c) { return Json(std::string(to_string(c.cluster.network.factors))); }},
      {"cluster.network.topology",
       [](SimConfig& c, const Json& v, W w, S) { c.cluster.network.topology = read_enum(v, w, kNetworkTopologies); },
       [](const SimConfig& c) { return Json(std::string(to_string(c.cluster.network.topology))); }},
      {"cluster.network.backbone_gbps",
       [](SimConfig& c, const Json& v, W w, S) { c.cluster.network.backbone_gbps = read_number(v, w, 0.0, true); },
       [](const SimConfig& c) { return Json(c.cluster.network.backbone_gbps); }},
      {"cluster.network.leaf_size",
       [](SimConfig& c, const Json& v, W w, S) {
         c.cluster.network.leaf_size = static_cast<int>(read_int(v, w, 1, 1 << 20));
       },
       [](const SimConfig& c) { return Json(c.cluster.network.leaf_size); }},
      {"cluster.network.uplink_gbps",
       [](SimConfig& c, const Json& v, W w, S) { c.cluster.network.uplink_gbps = read_number(v, w, 0.0, true); },
       [](const SimConfig& c) { return Json(c.cluster.network.uplink_gbps); }},

      {"policy.variant",
       [](SimConfig& c, const Json& v, W w, S) { c.policy.variant = read_enum(v, w, kPolicyVariants); },
       [](const SimConfig& c) { return Json(std::string(to_string(c.policy.variant))); }},
      {"policy.r_ms", [](SimConfig& c, const Json& v, W w, S) { c.policy.r_ms = read_number(v, w, 0.0); },
       [](const SimConfig& c) { return Json(c.policy.r_ms); }},
      {"policy.max_depth",
       [](SimConfig& c, const Json& v, W w, S) { c.policy.limits.max_depth = static_cast<int>(read_int(v, w, 0, 32)); },
       [](const SimConfig& c) { return Json(c.policy.limits.max_depth); }},
      {"policy.min_edge",
       [](SimConfig& c, const Json& v, W w, S) { c.policy.limits.min_edge = read_int(v, w, 1, kMaxVoxels); },
       [](const SimConfig& c) { return Json(c.policy.limits.min_edge); }},
      {"policy.scheduler",
       [](SimConfig& c, const Json& v, W w, S) { c.policy.scheduler = read_enum(v, w, kSchedulers); },
       [](const SimConfig& c) { return Json(std::string(to_string(c.policy.scheduler))); }},
      {"policy.baseline", [](SimConfig& c, const Json& v, W w, S) { c.policy.baseline = read_enum(v, w, kBaselines); },
       [](const SimConfig& c) { return Json(std::string(to_string(c.policy.baseline))); }},
      {"policy.equalizer_damping",
       [](SimConfig& c, const Json& v, W w, S) { c.policy.equalizer_damping = read_number(v, w, 0.0, false, 1.0); },
       [](const SimConfig& c) { return Json(c.policy.equalizer_damping); }},

      {"camera.frames",
       [](SimConfig& c, const Json& v, W w, S) { c.camera.frames = static_cast<int>(read_int(v, w, 1, 100'000'000)); },
       [](const SimConfig& c) { return Json(c.camera.frames); }},
      {"camera.seed", [](SimConfig& c, const Json& v, W w, S) { c.camera.seed = read_seed(v, w); },
       [](const SimConfig& c) { return Json(c.camera.seed); }},
      {"camera.seeds",
       [](SimConfig& c, const Json& v, W w, S) {
         c.camera_seeds.list.clear();
         c.camera_seeds.count = 1;
         if (v.is_number()) {
           c.camera_seeds.count = static_cast<int>(read_int(v, w, 1, kMaxCameraSeeds));
           return;
         }
         const std::string expected = "a count in [1, " + std::to_string(kMaxCameraSeeds) +
                                      "] or a non-empty list of at most that many distinct camera seeds";
         if (!v.is_array() || v.empty() || v.size() > static_cast<std::size_t>(kMaxCameraSeeds)) w.fail(expected, v);
         for (std::size_t i = 0; i < v.size(); ++i) {
           const std::uint64_t s = read_seed(v[i], w / i);
           if (std::find(c.camera_seeds.list.begin(), c.camera_seeds.list.end(), s) != c.camera_seeds.list.end()) {
             (w / i).fail("a seed not listed before", v[i]);
           }
           c.camera_seeds.list.push_back(s);
         }
       },
       [](const SimConfig& c) {
         return c.camera_seeds.list.empty() ? Json(c.camera_seeds.count) : Json(c.camera_seeds.list);
       }},
      {"camera.candidates",
       [](SimConfig& c, const Json& v, W w, S) {
         c.camera.candidates = static_cast<int>(read_int(v, w, 1, 1'000'000));
       },
       [](const SimConfig& c) { return Json(c.camera.candidates); }},
      {"camera.max_distance",
       [](SimConfig& c, const Json& v, W w, S) { c.camera.max_distance = read_number(v, w, 0.0, true); },
       [](const SimConfig& c) { return Json(c.camera.max_distance); }},
      {"camera.max_step", [](SimConfig& c, const Json& v, W w, S) { c.camera.max_step = read_number(v, w, 0.0, true); },
       [](const SimConfig& c) { return Json(c.camera.max_step); }},

      {"costs.source",
       [](SimConfig& c, const Json& v, W w, S) {
         const std::string name = read_choice(v, w, {"closed_form", "model", "content", "trace"});
         for (const auto& [kind, n] : kCostSources) {
           if (n == name) c.costs.source = kind;
         }
       },
       [](const SimConfig& c) { return Json(std::string(cost_source_name(c.costs.source))); }},
      {"costs.trace",
       [](SimConfig& c, const Json& v, W w, S base_dir) { c.costs.trace_path = read_path(v, w, base_dir); },
       [](const SimConfig& c) { return Json(c.costs.trace_path); }},
      {"costs.model", [](SimConfig& c, const Json& v, W w, S) { c.costs.model = read_enum(v, w, kCostModelPresets); },
       [](const SimConfig& c) { return Json(std::string(to_string(c.costs.model))); }},
      {"costs.alpha", [](SimConfig& c, const Json& v, W w, S) { c.costs.coefficients.alpha = read_number(v, w, 0.0); },
       [](const SimConfig& c) { return Json(c.costs.coefficients.alpha); }},
      {"costs.beta", [](SimConfig& c, const Json& v, W w, S) { c.costs.coefficients.beta = read_number(v, w, 0.0); },
       [](const SimConfig& c) { return Json(c.costs.coefficients.beta); }},
      {"costs.gamma", [](SimConfig& c, const Json& v, W w, S) { c.costs.coefficients.gamma = read_number(v, w, 0.0); },
       [](const SimConfig& c) { return Json(c.costs.coefficients.gamma); }},
      {"costs.delta", [](SimConfig& c, const Json& v, W w, S) { c.costs.coefficients.delta = read_number(v, w, 0.0); },
       [](const SimConfig& c) { return Json(c.costs.coefficients.delta); }},
      {"costs.subsample",
       [](SimConfig& c, const Json& v, W w, S) { c.costs.subsample = static_cast<int>(read_int(v, w, 1, 4096)); },
       [](const SimConfig& c) { return Json(c.costs.subsample); }},
      {"costs.cell",
       [](SimConfig& c, const Json& v, W w, S) { c.costs.cell = static_cast<int>(read_int(v, w, 1, 4096)); },
       [](const SimConfig& c) { return Json(c.costs.cell); }},
      {"costs.cell_samples",
       [](SimConfig& c, const Json& v, W w, S) { c.costs.cell_samples = static_cast<int>(read_int(v, w, 1, 4096)); },
       [](const SimConfig& c) { return Json(c.costs.cell_samples); }},
      {"costs.reference",
       [](SimConfig& c, const Json& v, W w, S base_dir) { c.costs.reference_path = read_path(v, w, base_dir); },
       [](const SimConfig& c) { return Json(c.costs.reference_path); }},

      {"effects", [](SimConfig& c, const Json& v, W w, S) { c.effects = read_effects(v, w); },
       [](const SimConfig& c) { return effects_to_json(c.effects); }},
      {"seed", [](SimConfig& c, const Json& v, W w, S) { c.seed = read_seed(v, w); },
       [](const SimConfig& c) { return Json(c.seed); }},
  };
  return list;
}

const Field* find_field(std::string_view key) {
  for (const auto& f : fields()) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

bool is_section(std::string_view key) {
  if (key.empty()) return true;
  const std::string prefix = std::string(key) + ".";
  return std::any_of(fields().begin(), fields().end(), [&](const Field& f) { return f.key.starts_with(prefix); });
}

// "effects.NAME.PARAM": one parameter of a listed effect.
bool split_effect_key(std::string_view key, const EffectSpec*& spec, const EffectParam*& param) {
  constexpr std::string_view prefix = "effects.";
  if (!key.starts_with(prefix)) return false;
  const std::string_view rest = key.substr(prefix.size());
  const auto dot = rest.find('.');
  if (dot == std::string_view::npos) return false;
  spec = find_effect(rest.substr(0, dot));
  if (spec == nullptr) return false;
  param = find_param(*spec, rest.substr(dot + 1));
  return param != nullptr;
}

bool is_config_key(std::string_view key) {
  const EffectSpec* spec = nullptr;
  const EffectParam* param = nullptr;
  return find_field(key) != nullptr || (!key.empty() && is_section(key)) || split_effect_key(key, spec, param);
}

// The keys directly below a section ("cluster" → devices, memory_mib, …, network), in schema order.
std::vector<std::string> children(std::string_view section) {
  std::vector<std::string> out;
  const std::string prefix = section.empty() ? "" : std::string(section) + ".";
  for (const auto& f : fields()) {
    if (!f.key.starts_with(prefix)) continue;
    const std::string_view rest = f.key.substr(prefix.size());
    std::string child(rest.substr(0, rest.find('.')));
    if (std::find(out.begin(), out.end(), child) == out.end()) out.push_back(std::move(child));
  }
  return out;
}

std::string pointer_of(std::string_view key) {
  std::string p = "/" + std::string(key);
  std::replace(p.begin(), p.end(), '.', '/');
  return p;
}

// costs.model sets the keys of its preset that no file, sweep or --set wrote, so an explicit value wins over the
// preset whichever comes first.
void apply_cost_model(SimConfig& config, const Origins& origins) {
  const CostModelSpec preset = cost_model_spec(config.costs.model);
  const auto unset = [&](std::string_view key) { return !origins.contains(key); };
  if (unset("costs.alpha")) config.costs.coefficients.alpha = preset.coefficients.alpha;
  if (unset("costs.beta")) config.costs.coefficients.beta = preset.coefficients.beta;
  if (unset("costs.gamma")) config.costs.coefficients.gamma = preset.coefficients.gamma;
  if (unset("policy.r_ms")) config.policy.r_ms = preset.r_ms;
}

// Applies one value at a dotted key: a field, a section (an object of its keys, merged) or an effect parameter.
void apply_key(SimConfig& config, Origins& origins, std::string_view key, const Json& value, const JsonWhere& where,
               const std::string& base_dir) {
  if (const Field* f = find_field(key)) {
    f->set(config, value, where, base_dir);
    origins.insert_or_assign(std::string(key), where);
    if (key == "costs.model") apply_cost_model(config, origins);
    return;
  }
  const EffectSpec* spec = nullptr;
  const EffectParam* param = nullptr;
  if (split_effect_key(key, spec, param)) {
    if (!spec->on(config.effects)) {
      where.fail_text("the effect " + std::string(spec->name) + " to be listed in effects",
                      "a configuration without it");
    }
    param->set(config.effects, value, where);
    origins.insert_or_assign(std::string(key), where);
    return;
  }
  read_object(value, where);
  for (const auto& [child, child_value] : value.items()) {
    const std::string child_key = key.empty() ? child : std::string(key) + "." + child;
    if (find_field(child_key) == nullptr && !is_section(child_key))
      fail_unknown_key(where / child, child, children(key));
    apply_key(config, origins, child_key, child_value, where / child, base_dir);
  }
}

[[noreturn]] void fail_unknown_config_key(const JsonWhere& where, std::string_view key) {
  std::string expected = "a dotted key of the experiment schema (see experiments/README.md)";
  if (const std::string near = closest_name(key, schema_keys()); !near.empty()) expected += ", such as " + near;
  where.fail_text(expected, "the unknown key \"" + std::string(key) + "\"");
}

JsonWhere where_of(const Origins& origins, std::string_view key, const std::string& source) {
  if (const auto it = origins.find(key); it != origins.end()) return it->second;
  return JsonWhere(source, pointer_of(key));
}

std::string mib_text(std::int64_t bytes) { return fixed(static_cast<double>(bytes) / static_cast<double>(mib(1)), 2); }

// What the points of one expansion read once and share (experiments/config.hpp expand_points): a trace's header and
// frame count, read once per file (the points of a sweep replay few traces), and the content rung's volume a trace
// header describes, resolved once per header and step (a volume file is read once). Owned by one expansion, on one
// thread.
class PointInputs {
 public:
  const TraceSummary& trace_summary(const std::string& path) {
    // Keyed by the file's size and time too, so that a file written anew is read anew.
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    const auto time = std::filesystem::last_write_time(path, ec).time_since_epoch().count();
    const std::string key = path + "\n" + std::to_string(size) + "\n" + std::to_string(time);
    if (const auto it = summaries_.find(key); it != summaries_.end()) return it->second;
    try {
      return summaries_.emplace(key, read_trace_summary(path)).first->second;
    } catch (const TraceError& e) {
      throw InputError(e.what());
    }
  }

  std::shared_ptr<const ContentVolume> content(const TraceHeader& h, double step, const JsonWhere& where) {
    const std::string key = h.volume_source + "\n" + h.transfer_function + "\n" + h.renderer + "\n" +
                            std::to_string(h.voxel_bytes) + "\n" + number_text(step);
    if (const auto it = volumes_.find(key); it != volumes_.end()) return it->second;
    try {
      return volumes_.emplace(key, content_volume(h, step)).first->second;
    } catch (const std::invalid_argument& e) {
      where.fail_text("a trace whose header describes a volume the content rung can build", e.what());
    }
  }

 private:
  std::map<std::string, TraceSummary, std::less<>> summaries_;
  std::map<std::string, std::shared_ptr<const ContentVolume>, std::less<>> volumes_;
};

// " (FIX)", or " (cluster.memory_mib: the default, …; FIX)" where no file, sweep or --set wrote the memory: the error
// line then points at a key the user never wrote, and says so.
std::string memory_hint(const Origins& origins, const std::string& fix) {
  if (origins.contains("cluster.memory_mib")) return " (" + fix + ")";
  return " (cluster.memory_mib: the default, which no file, sweep or --set writes; " + fix + ")";
}

// What only a whole point can tell: list lengths against the device count, memory for bricks, the trace file.
void validate_point(SimConfig& c, const Origins& origins, const std::string& source, PointInputs& inputs) {
  const auto at = [&](std::string_view key) { return where_of(origins, key, source); };
  std::optional<BrickGrid> grid;
  try {
    grid.emplace(c.scene.volume, c.scene.brick_size);
  } catch (const std::invalid_argument& e) {
    at("scene.brick_size").fail_text("a brick size that gives a usable grid", e.what());
  }
  if (c.camera_seeds.list.empty() && c.camera.seed > kMaxSeed - static_cast<std::uint64_t>(c.camera_seeds.count - 1)) {
    at("camera.seeds")
        .fail_text("at most " + std::to_string(kMaxSeed - c.camera.seed + 1) + " seeds from camera.seed " +
                       std::to_string(c.camera.seed) + " (seeds end at 2^63 - 1)",
                   std::to_string(c.camera_seeds.count));
  }
  const auto devices = static_cast<std::size_t>(c.cluster.devices);
  const auto& memory = c.cluster.memory_mib;
  if (memory.size() != 1 && memory.size() != devices) {
    at("cluster.memory_mib")
        .fail_text("one memory size or " + std::to_string(devices) + " (one per device)",
                   std::to_string(memory.size()));
  }
  if (!c.cluster.speeds.empty() && c.cluster.speeds.size() != devices) {
    at("cluster.speeds")
        .fail_text("no speeds or " + std::to_string(devices) + " (one per device)",
                   std::to_string(c.cluster.speeds.size()));
  }
  if (!c.cluster.speeds.empty() && !c.effects.device_speeds) {
    at("cluster.speeds").fail_text("the device_speeds effect in effects when speeds are given", "speeds without it");
  }
  const std::int64_t brick_bytes = grid->max_device_bytes(c.scene.voxel_bytes);
  const std::int64_t reserve = mib(c.cluster.reserve_mib);
  // The memory a device needs for `bricks` bricks, as --set would give it.
  const auto needed_mib = [&](std::int64_t bricks) {
    return c.cluster.reserve_mib + (bricks * brick_bytes + mib(1) - 1) / mib(1);
  };
  std::int64_t total_capacity = 0;
  for (std::size_t d = 0; d < devices; ++d) {
    const std::size_t i = memory.size() == 1 ? 0 : d;
    const std::int64_t usable = mib(memory[i]) - reserve;
    if (usable < brick_bytes) {
      const JsonWhere w = memory.size() == 1 ? at("cluster.memory_mib") : at("cluster.memory_mib") / i;
      w.fail_text("room for at least one brick of " + std::to_string(brick_bytes) + " bytes (" + mib_text(brick_bytes) +
                      " MiB) above the reserve of " + std::to_string(c.cluster.reserve_mib) + " MiB",
                  std::to_string(memory[i]) + " MiB" +
                      memory_hint(origins, "--set cluster.memory_mib=" + std::to_string(needed_mib(1)) +
                                               " or more, or a smaller scene.brick_size"));
    }
    total_capacity += bricks_per_device(mib(memory[i]), reserve, brick_bytes);
  }
  if (total_capacity < grid->brick_count() && !c.effects.brick_upload) {
    at("cluster.memory_mib")
        .fail_text("room for each of the " + std::to_string(grid->brick_count()) +
                       " bricks at least once (or the brick_upload effect)",
                   "room for " + std::to_string(total_capacity) + " on " + std::to_string(devices) + " devices" +
                       memory_hint(origins, (memory.size() == 1
                                                 ? "--set cluster.memory_mib=" +
                                                       std::to_string(needed_mib((grid->brick_count() + devices - 1) /
                                                                                 static_cast<std::int64_t>(devices))) +
                                                       " or more, "
                                                 : std::string("more memory, ")) +
                                                "more devices or the brick_upload effect"));
  }
  if (c.effects.image_transfer && c.effects.image_transfer->compositor >= c.cluster.devices) {
    at("effects").fail_text("a compositor device id below " + std::to_string(devices),
                            std::to_string(c.effects.image_transfer->compositor));
  }
  if (c.effects.image_transfer && c.effects.image_transfer->compositors > c.cluster.devices) {
    at("effects").fail_text("at most " + std::to_string(devices) + " compositors (one per device)",
                            std::to_string(c.effects.image_transfer->compositors));
  }
  // A trace the point reads (its costs, its volume, or the reference its jobs are compared with) must exist and have
  // been captured for this scene and camera path; checked before any point runs.
  const auto check_trace = [&](std::string_view key, const std::string& path, const std::string& why) {
    std::error_code ec;
    if (path.empty()) at(key).fail_text("a trace file for " + why, "none");
    if (!std::filesystem::is_regular_file(path, ec)) {
      const bool dir = std::filesystem::is_directory(path, ec);
      at(key).fail_text("an existing trace file", "\"" + path + "\" (" + (dir ? "a directory" : "no such file") + ")");
    }
    // A trace of another scene is named at the key that differs; a trace has one camera path, so every camera seed
    // of the point must be its seed.
    const TraceSummary& t = inputs.trace_summary(path);
    for (const std::uint64_t s : camera_seeds_of(c)) {
      SimConfig one = c;
      one.camera.seed = s;
      if (const auto m = trace_mismatch(t.header, t.frames, one)) {
        const bool seeds = m->key == "camera.seed" && camera_seeds_of(c).size() > 1;
        at(seeds ? "camera.seeds" : m->key)
            .fail_text(
                m->trace_value + " as in the trace " + path +
                    (seeds ? " (its one camera path; for several, a cost rung fitted to it by brickyard calibrate, "
                             "as experiments/table1-h100-paths.json does)"
                           : ""),
                seeds ? std::to_string(s) + " among the camera seeds" : m->value);
      }
    }
  };
  if (c.costs.source == CostSourceKind::trace) check_trace("costs.trace", c.costs.trace_path, "costs.source \"trace\"");
  if (c.costs.source == CostSourceKind::content) {
    check_trace("costs.trace", c.costs.trace_path, "costs.source \"content\" (its header describes the volume)");
    c.costs.content = inputs.content(inputs.trace_summary(c.costs.trace_path).header, c.scene.step, at("costs.trace"));
  }
  if (!c.costs.reference_path.empty()) check_trace("costs.reference", c.costs.reference_path, "costs.reference");
  // The simulator's own checks, in case it knows a rule this schema does not (its message names the field).
  try {
    validate_config(c);
  } catch (const std::invalid_argument& e) {
    throw InputError(source + ": " + e.what());
  }
}

std::string params_text(const Json& params) {
  std::vector<std::string> parts;
  for (const auto& [k, v] : params.items())
    parts.push_back(k + "=" + (v.is_string() ? v.get<std::string>() : describe(v)));
  return join(parts);
}

}  // namespace

std::vector<std::string> schema_keys() {
  std::vector<std::string> keys;
  std::set<std::string, std::less<>> sections;
  for (const auto& f : fields()) {
    // Each section once, before its first field.
    for (std::size_t dot = f.key.find('.'); dot != std::string_view::npos; dot = f.key.find('.', dot + 1)) {
      const std::string section(f.key.substr(0, dot));
      if (sections.insert(section).second) keys.push_back(section);
    }
    keys.emplace_back(f.key);
    if (f.key == "effects") {
      for (const auto& spec : effect_specs()) {
        for (const auto& p : spec.params)
          keys.push_back("effects." + std::string(spec.name) + "." + std::string(p.name));
      }
    }
  }
  return keys;
}

Experiment parse_experiment(const Json& doc, const std::string& source, const std::string& base_dir) {
  const JsonWhere root(source);
  read_object(doc, root);
  Experiment e;
  e.source = source;
  e.base_dir = base_dir;
  e.name = std::filesystem::path(source).stem().string();
  std::vector<std::string> allowed{"name", "description", "compare", "sweep"};
  for (const auto& c : children("")) allowed.push_back(c);
  allowed.emplace_back("render");
  for (const auto& [key, value] : doc.items()) {
    const JsonWhere at = root / key;
    if (key == "name") {
      e.name = read_string(value, at);
      if (e.name.empty()) at.fail("a non-empty name", value);
    } else if (key == "description") {
      e.description = read_string(value, at);
    } else if (key == "compare") {
      e.compare = read_choice(value, at, {"table1", "network", "fidelity"});
    } else if (key == "render") {
      read_render_options(value, at, base_dir);  // brickyard render's section: checked here, used there
    } else if (key == "sweep") {
      read_object(value, at);
      for (const auto& [axis_key, values] : value.items()) {
        const JsonWhere axis_at = at / axis_key;
        if (!is_config_key(axis_key)) fail_unknown_config_key(axis_at, axis_key);
        read_array(values, axis_at, 1);
        SweepAxis axis{axis_key, {}, {}};
        for (std::size_t i = 0; i < values.size(); ++i) {
          axis.values.push_back(values[i]);
          axis.where.push_back(axis_at / i);
        }
        e.sweep.push_back(std::move(axis));
      }
    } else if (find_field(key) != nullptr || is_section(key)) {
      apply_key(e.base, e.base_origins, key, value, at, base_dir);
    } else {
      fail_unknown_key(at, key, allowed);
    }
  }
  return e;
}

Experiment load_experiment(const std::string& path) {
  const Json doc = read_json_file(path, path);
  return parse_experiment(doc, path, std::filesystem::path(path).parent_path().string());
}

namespace {

// "A:B" or "A:B:STEP" (integers, STEP > 0, A <= B): A, A + STEP, … up to B. Anything without a colon or with other
// characters is no range (std::nullopt); a range that is malformed is an error.
std::optional<std::vector<Json>> parse_range(const std::string& piece, const JsonWhere& where) {
  if (piece.find(':') == std::string::npos || piece.find_first_not_of("0123456789:-+") != std::string::npos) {
    return std::nullopt;
  }
  const std::string expected = "a range A:B or A:B:STEP of integers with A <= B and STEP >= 1";
  std::vector<std::int64_t> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t colon = piece.find(':', start);
    const std::string part = piece.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    std::int64_t v = 0;
    const char* first = part.data() + (part.starts_with('+') ? 1 : 0);
    const auto [end, ec] = std::from_chars(first, part.data() + part.size(), v);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size()) where.fail_text(expected, piece);
    parts.push_back(v);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() > 3) where.fail_text(expected, piece);
  const std::int64_t lo = parts[0], hi = parts[1], step = parts.size() == 3 ? parts[2] : 1;
  if (lo > hi || step < 1) where.fail_text(expected, piece);
  // hi - lo in unsigned arithmetic cannot overflow for lo <= hi.
  const std::uint64_t count =
      (static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo)) / static_cast<std::uint64_t>(step) + 1;
  if (count > 1'000'000) where.fail_text("a range of at most 1000000 values", piece);
  std::vector<Json> values;
  for (std::uint64_t k = 0; k < count; ++k) {
    values.emplace_back(
        static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) + k * static_cast<std::uint64_t>(step)));
  }
  return values;
}

}  // namespace

SetOption parse_set_option(std::string_view text, bool render_section) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw InputError("--set " + std::string(text) + ": expected KEY=VALUE[,VALUE...], got no KEY=");
  }
  SetOption option;
  option.key = std::string(text.substr(0, eq));
  const JsonWhere where("--set " + option.key);
  if (!is_config_key(option.key) && !(render_section && option.key.starts_with("render.")))
    fail_unknown_config_key(where, option.key);
  const std::string_view values = text.substr(eq + 1);
  // Split at commas that are not inside brackets, braces or a string.
  int depth = 0;
  bool in_string = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= values.size(); ++i) {
    const char c = i < values.size() ? values[i] : ',';
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth <= 0) {
      const std::string piece(values.substr(start, i - start));
      if (piece.empty()) where.fail_text("a value after = (values are separated by commas)", "an empty value");
      if (const auto range = parse_range(piece, where)) {
        option.values.insert(option.values.end(), range->begin(), range->end());
      } else if (piece.front() == '[' || piece.front() == '{') {
        // A list or an object is JSON or an error, never a string that happens to start with a bracket.
        option.values.push_back(parse_json_text(piece, where.source()));
      } else {
        try {
          option.values.push_back(Json::parse(piece));
        } catch (const Json::exception&) {
          // A bare word (standard) or a number beyond double range (1e400): a string, which the key's type check
          // then names.
          option.values.emplace_back(piece);
        }
      }
      start = i + 1;
    }
  }
  if (depth != 0 || in_string) {
    where.fail_text("KEY=VALUE[,VALUE...] with balanced brackets and quotes", "'" + std::string(values) + "'");
  }
  return option;
}

void apply_set(Experiment& experiment, const SetOption& option) {
  const JsonWhere where(option.option.empty() ? "--set " + option.key : option.option);
  for (auto& axis : experiment.sweep) {
    if (axis.key != option.key) continue;
    axis.values = option.values;
    axis.where.assign(option.values.size(), where);
    return;
  }
  if (option.values.size() > 1) {
    // A later --set wins: an earlier one-value --set of the key it now sweeps would overwrite the sweep.
    std::erase_if(experiment.overrides, [&](const Override& o) { return o.key == option.key; });
    experiment.sweep.push_back({option.key, option.values, std::vector<JsonWhere>(option.values.size(), where)});
    return;
  }
  experiment.overrides.push_back({option.key, option.values.front(), where});
}

// The keys a value given for `key` writes: itself for a field; for a section, the keys its object value names, down
// to the fields (a section given something else than an object writes all of it, and fails later).
void written_keys(const std::string& key, const Json& value, std::vector<std::string>& out) {
  if (is_section(key) && value.is_object()) {
    for (const auto& [child, child_value] : value.items()) written_keys(key + "." + child, child_value, out);
    return;
  }
  out.push_back(key);
}

// Whether some value of key `a` and some value of key `b` write the same key, or one writes a key that holds the
// other's (the field `effects` holds every effects.NAME.PARAM).
bool overwrites(const std::string& a, const std::vector<Json>& a_values, const std::string& b,
                const std::vector<Json>& b_values) {
  std::vector<std::string> wa, wb;
  for (const Json& v : a_values) written_keys(a, v, wa);
  for (const Json& v : b_values) written_keys(b, v, wb);
  const auto holds = [](std::string_view outer, std::string_view inner) {
    return inner.size() > outer.size() && inner.starts_with(outer) && inner[outer.size()] == '.';
  };
  for (const std::string& x : wa) {
    for (const std::string& y : wb) {
      if (x == y || holds(x, y) || holds(y, x)) return true;
    }
  }
  return false;
}

// A swept key and another swept or --set key of which one writes the other would overwrite one another, and a
// point's params would name a value it did not run with.
void check_no_overlap(const Experiment& experiment) {
  const auto& sweep = experiment.sweep;
  for (std::size_t a = 0; a < sweep.size(); ++a) {
    const auto clash = [&](const std::string& other, const JsonWhere& other_where) {
      other_where.fail_text("keys that do not write a swept key (" + sweep[a].key + " at " +
                                sweep[a].where.front().source() + " would be overwritten)",
                            other);
    };
    for (std::size_t b = a + 1; b < sweep.size(); ++b) {
      if (overwrites(sweep[a].key, sweep[a].values, sweep[b].key, sweep[b].values)) {
        clash(sweep[b].key, sweep[b].where.front());
      }
    }
    for (const auto& o : experiment.overrides) {
      if (overwrites(sweep[a].key, sweep[a].values, o.key, {o.value})) clash(o.key, o.where);
    }
  }
}

namespace {

// A key swept over one value twice would run the same point twice; on the command line that is most often a list
// value written without brackets (--set scene.volume=2048,2048,1024 sweeps three cubes).
void check_distinct_values(const Experiment& experiment) {
  for (const auto& axis : experiment.sweep) {
    std::set<Json> seen;  // a range may give a million values
    for (std::size_t i = 0; i < axis.values.size(); ++i) {
      if (seen.insert(axis.values[i]).second) continue;
      std::string expected = "values that differ (" + axis.key + " lists " + describe(axis.values[i]) + " twice";
      if (axis.where[i].pointer().empty()) expected += "; one list value is written in brackets, [A,B,C]";
      axis.where[i].fail_text(expected + ")", describe(axis.values[i]));
    }
  }
}

// A key that no point reads would silently leave the run as it was without it: each cost source reads its own keys
// (the trace no coefficients, the model no trace), and a baseline none of the paper's job trees and scheduler. A value
// other than the default is refused at the place that wrote it; a default written out (a point's config.json names
// every key) reads as given.
void check_keys_read(const std::vector<Point>& points) {
  struct Decider {
    std::string_view key;
    std::function<std::string(const SimConfig&)> value;
  };
  const Decider source{"costs.source",
                       [](const SimConfig& c) { return std::string(cost_source_name(c.costs.source)); }};
  const Decider baseline{"policy.baseline",
                         [](const SimConfig& c) { return std::string(to_string(c.policy.baseline)); }};
  struct Reader {
    std::string_view key;
    const Decider* decider;
    std::vector<std::string> readers;               // the decider's values that read the key, the likeliest first
    std::function<bool(const SimConfig&)> changed;  // whether the key's value is not the default
  };
  const SimConfig d{};
  const auto preset = [](const SimConfig& c) { return cost_model_spec(c.costs.model); };
  const std::vector<std::string> coefficient_readers{"model", "closed_form", "content"};
  const std::vector<Reader> readers{
      {"costs.trace", &source, {"trace", "content"}, [](const SimConfig& c) { return !c.costs.trace_path.empty(); }},
      {"costs.alpha", &source, coefficient_readers,
       [&](const SimConfig& c) { return c.costs.coefficients.alpha != preset(c).coefficients.alpha; }},
      {"costs.beta", &source, coefficient_readers,
       [&](const SimConfig& c) { return c.costs.coefficients.beta != preset(c).coefficients.beta; }},
      {"costs.gamma", &source, coefficient_readers,
       [&](const SimConfig& c) { return c.costs.coefficients.gamma != preset(c).coefficients.gamma; }},
      {"costs.subsample",
       &source,
       {"model", "content"},
       [&](const SimConfig& c) { return c.costs.subsample != d.costs.subsample; }},
      {"costs.cell", &source, {"content"}, [&](const SimConfig& c) { return c.costs.cell != d.costs.cell; }},
      {"costs.cell_samples",
       &source,
       {"content"},
       [&](const SimConfig& c) { return c.costs.cell_samples != d.costs.cell_samples; }},
      // A baseline plans whole bricks (or shares of one) itself; replicated keeps the variant's distribution.
      {"policy.variant",
       &baseline,
       {"none", "replicated"},
       [&](const SimConfig& c) { return c.policy.variant != d.policy.variant; }},
      {"policy.r_ms", &baseline, {"none"}, [&](const SimConfig& c) { return c.policy.r_ms != preset(c).r_ms; }},
      {"policy.max_depth",
       &baseline,
       {"none"},
       [&](const SimConfig& c) { return c.policy.limits.max_depth != d.policy.limits.max_depth; }},
      {"policy.min_edge",
       &baseline,
       {"none"},
       [&](const SimConfig& c) { return c.policy.limits.min_edge != d.policy.limits.min_edge; }},
      {"policy.scheduler",
       &baseline,
       {"none"},
       [&](const SimConfig& c) { return c.policy.scheduler != d.policy.scheduler; }},
      {"policy.equalizer_damping", &baseline, {"equalizer"}, [&](const SimConfig& c) {
         return c.policy.equalizer_damping != d.policy.equalizer_damping;
       }}};
  const auto alternatives = [](const auto& names) {  // "a", "a or b", "a, b or c"
    std::string text;
    std::size_t i = 0;
    for (const std::string& n : names) {
      if (i > 0) text += i + 1 == names.size() ? " or " : ", ";
      text += "\"" + n + "\"";
      ++i;
    }
    return text;
  };
  for (const Reader& r : readers) {
    const auto written = std::find_if(points.begin(), points.end(),
                                      [&](const Point& p) { return p.origins.contains(r.key) && r.changed(p.config); });
    if (written == points.end()) continue;
    std::set<std::string> used;
    for (const Point& p : points) used.insert(r.decider->value(p.config));
    if (std::any_of(r.readers.begin(), r.readers.end(), [&](const std::string& v) { return used.contains(v); }))
      continue;
    const std::string decider(r.decider->key);
    written->origins.find(r.key)->second.fail_text(
        decider + " " + alternatives(r.readers) + " at some point to read it (--set " + decider + "=" +
            r.readers.front() + ")",
        decider + " " + alternatives(used) + " at every point, which does not read " + std::string(r.key));
  }
}

}  // namespace

std::vector<Point> expand_points(const Experiment& experiment) {
  check_no_overlap(experiment);
  check_distinct_values(experiment);
  std::size_t count = 1;
  for (const auto& axis : experiment.sweep) {
    count *= axis.values.size();
    if (count > 1'000'000) {
      throw InputError(experiment.source + ": /sweep: expected at most 1000000 points, got more (the keys cross)");
    }
  }
  std::vector<Point> points;
  points.reserve(count);
  PointInputs inputs;
  std::vector<std::size_t> index(experiment.sweep.size(), 0);
  for (std::size_t n = 0; n < count; ++n) {
    Point p{Json::object(), experiment.base, experiment.base_origins, {}};
    for (std::size_t a = 0; a < experiment.sweep.size(); ++a) {
      const SweepAxis& axis = experiment.sweep[a];
      const Json& value = axis.values[index[a]];
      p.params[axis.key] = value;
      const std::string base_dir = axis.where[index[a]].source() == experiment.source ? experiment.base_dir : "";
      apply_key(p.config, p.origins, axis.key, value, axis.where[index[a]], base_dir);
    }
    for (const auto& o : experiment.overrides) apply_key(p.config, p.origins, o.key, o.value, o.where, "");
    try {
      validate_point(p.config, p.origins, experiment.source, inputs);
    } catch (const InputError& e) {
      if (count == 1) throw;
      throw InputError(std::string(e.what()) + " (at point " + std::to_string(n) + ": " + params_text(p.params) + ")");
    }
    p.camera_seeds = camera_seeds_of(p.config);
    points.push_back(std::move(p));
    // Odometer: the last axis varies fastest.
    for (std::size_t a = experiment.sweep.size(); a-- > 0;) {
      if (++index[a] < experiment.sweep[a].values.size()) break;
      index[a] = 0;
    }
  }
  check_keys_read(points);
  return points;
}

std::vector<std::uint64_t> camera_seeds_of(const SimConfig& config) {
  if (!config.camera_seeds.list.empty()) return config.camera_seeds.list;
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < config.camera_seeds.count; ++k)
    seeds.push_back(config.camera.seed + static_cast<std::uint64_t>(k));
  return seeds;
}

Json config_to_json(const SimConfig& config) {
  Json doc = Json::object();
  for (const auto& f : fields()) {
    Json* node = &doc;
    std::string_view rest = f.key;
    for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
      node = &(*node)[std::string(rest.substr(0, dot))];
      rest = rest.substr(dot + 1);
    }
    (*node)[std::string(rest)] = f.get(config);
  }
  return doc;
}

}  // namespace brickyard
