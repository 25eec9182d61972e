// The experiment schema in process: defaults from the structs, every key reaching its field, sweeps crossing in
// order, --set parsing, effects, and the shipped experiment files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "core/brick_grid.hpp"
#include "experiments/commands.hpp"
#include "experiments/config.hpp"
#include "sim/rung_costs.hpp"

namespace brickyard {
namespace {

Experiment parse(const char* text, const std::string& base_dir = "") {
  return parse_experiment(Json::parse(text), "exp.json", base_dir);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ExperimentSchema, AnEmptyExperimentIsTheDefaultConfiguration) {
  const Experiment e = parse("{}");
  EXPECT_EQ(config_to_json(e.base), config_to_json(SimConfig{}));
  EXPECT_EQ(e.name, "exp");
  EXPECT_TRUE(e.sweep.empty());
  EXPECT_EQ(expand_points(e).size(), 1u);
}

TEST(ExperimentSchema, EveryKeyReachesItsField) {
  const Experiment e = parse(R"({
    "scene": {"volume": [100, 200, 300], "voxel_bytes": 4, "brick_size": 50, "image": [640, 480], "fov_deg": 40,
              "step": 0.5},
    "cluster": {"devices": 3, "memory_mib": [512, 1024, 2048], "reserve_mib": 64, "speeds": [1, 2, 0.5],
                "network": {"latency_us": 2, "bandwidth_gbps": 100}},
    "policy": {"variant": "cluster-no-split", "r_ms": 2.5, "max_depth": 4, "min_edge": 16, "scheduler": "improved"},
    "camera": {"frames": 77, "seed": 9, "candidates": 3, "max_distance": 1.5, "max_step": 0.02},
    "costs": {"source": "model", "alpha": 2e-6, "beta": 1e-5, "gamma": 0.01, "subsample": 4},
    "effects": ["device_speeds", {"name": "estimate_noise", "relative_sigma": 0.1}],
    "seed": 42
  })");
  const SimConfig& c = e.base;
  EXPECT_EQ(c.scene.volume, (Extent3{100, 200, 300}));
  EXPECT_EQ(c.scene.voxel_bytes, 4);
  EXPECT_EQ(c.scene.brick_size, 50);
  EXPECT_EQ(c.scene.image_width, 640);
  EXPECT_EQ(c.scene.image_height, 480);
  EXPECT_EQ(c.scene.fov_y_deg, 40);
  EXPECT_EQ(c.scene.step, 0.5);
  EXPECT_EQ(c.cluster.devices, 3);
  EXPECT_EQ(c.cluster.memory_mib, (std::vector<std::int64_t>{512, 1024, 2048}));
  EXPECT_EQ(c.cluster.reserve_mib, 64);
  EXPECT_EQ(c.cluster.speeds, (std::vector<double>{1, 2, 0.5}));
  EXPECT_EQ(c.cluster.network.latency_us, 2);
  EXPECT_EQ(c.cluster.network.bandwidth_gbps, 100);
  EXPECT_EQ(c.policy.variant, PolicyVariant::cluster_no_split);
  EXPECT_EQ(c.policy.r_ms, 2.5);
  EXPECT_EQ(c.policy.limits.max_depth, 4);
  EXPECT_EQ(c.policy.limits.min_edge, 16);
  EXPECT_EQ(c.policy.scheduler, SchedulerKind::improved);
  EXPECT_EQ(c.camera.frames, 77);
  EXPECT_EQ(c.camera.seed, 9u);
  EXPECT_EQ(c.camera.candidates, 3);
  EXPECT_EQ(c.camera.max_distance, 1.5);
  EXPECT_EQ(c.camera.max_step, 0.02);
  EXPECT_EQ(c.costs.source, CostSourceKind::model);
  EXPECT_EQ(c.costs.coefficients.alpha, 2e-6);
  EXPECT_EQ(c.costs.coefficients.beta, 1e-5);
  EXPECT_EQ(c.costs.coefficients.gamma, 0.01);
  EXPECT_EQ(c.costs.subsample, 4);
  EXPECT_TRUE(c.effects.device_speeds);
  ASSERT_TRUE(c.effects.estimate_noise.has_value());
  EXPECT_EQ(c.effects.estimate_noise->relative_sigma, 0.1);
  EXPECT_FALSE(c.effects.image_transfer.has_value());
  EXPECT_EQ(c.seed, 42u);
}

TEST(ExperimentSchema, AKeyNotWrittenKeepsTheStructDefault) {
  const Experiment e = parse(R"({"scene": {"brick_size": 128}})");
  EXPECT_EQ(e.base.scene.volume, SceneParams{}.volume);
  EXPECT_EQ(e.base.scene.image_width, SceneParams{}.image_width);
  EXPECT_EQ(e.base.policy.r_ms, PolicyParams{}.r_ms);
}

TEST(ExperimentSchema, TheResolvedConfigurationParsesBackToItself) {
  const Experiment e = parse(R"({
    "scene": {"volume": [64, 96, 128], "brick_size": 32},
    "cluster": {"devices": 2, "memory_mib": [10, 20], "speeds": [1, 3]},
    "effects": ["device_speeds", "image_transfer", {"name": "compositing", "ns_per_pixel_layer": 1.5},
                {"name": "scheduler_time", "measured": true}, "timing_broadcast", "brick_upload", "estimate_noise"],
    "camera": {"seed": 9223372036854775807}
  })");
  const Json resolved = config_to_json(e.base);
  const Experiment back = parse_experiment(resolved, "resolved.json", "");
  EXPECT_EQ(config_to_json(back.base), resolved);
  EXPECT_EQ(back.base.camera.seed, 9223372036854775807ULL);
}

// Seeds take the range of the command line's --seed and of a trace header, [0, 2^63 - 1], in every key that has one.
TEST(ExperimentSchema, ASeedAboveTwoToTheSixtyThreeMinusOneIsRefusedWithItsRange) {
  for (const char* text : {R"({"seed": 9223372036854775808})", R"({"camera": {"seed": 18446744073709551615}})",
                           R"({"seed": -1})", R"({"camera": {"seed": 1.5}})"}) {
    EXPECT_NE(error_of([&] { parse(text); }).find("expected an integer in [0, 9223372036854775807]"), std::string::npos)
        << text << ": " << error_of([&] { parse(text); });
  }
  EXPECT_EQ(parse(R"({"seed": 9.0})").base.seed, 9u);
}

TEST(ExperimentSchema, SweepKeysCrossInFileOrderWithTheFirstVaryingSlowest) {
  const Experiment e = parse(R"({"sweep": {"policy.variant": ["standard", "cluster"], "cluster.devices": [4, 6, 8]}})");
  const auto points = expand_points(e);
  ASSERT_EQ(points.size(), 6u);
  const std::vector<std::pair<PolicyVariant, int>> expected{{PolicyVariant::standard, 4}, {PolicyVariant::standard, 6},
                                                            {PolicyVariant::standard, 8}, {PolicyVariant::cluster, 4},
                                                            {PolicyVariant::cluster, 6},  {PolicyVariant::cluster, 8}};
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(points[i].config.policy.variant, expected[i].first) << i;
    EXPECT_EQ(points[i].config.cluster.devices, expected[i].second) << i;
    EXPECT_EQ(points[i].params.dump(),
              Json({{"policy.variant", to_string(expected[i].first)}, {"cluster.devices", expected[i].second}}).dump());
  }
}

TEST(ExperimentSchema, ASweptSectionMergesItsKeysIntoThatSection) {
  const Experiment e = parse(R"({"cluster": {"network": {"latency_us": 7}},
                                 "sweep": {"cluster.network": [{"bandwidth_gbps": 1}, {"bandwidth_gbps": 100}]}})");
  const auto points = expand_points(e);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1].config.cluster.network.bandwidth_gbps, 100);
  EXPECT_EQ(points[1].config.cluster.network.latency_us, 7) << "keys the swept object does not name stay";
}

TEST(ExperimentSchema, AnEffectParameterCanBeSweptWhenTheEffectIsListed) {
  const Experiment e =
      parse(R"({"effects": ["estimate_noise"], "sweep": {"effects.estimate_noise.relative_sigma": [0, 0.2]}})");
  const auto points = expand_points(e);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1].config.effects.estimate_noise->relative_sigma, 0.2);
  const Experiment unlisted = parse(R"({"sweep": {"effects.estimate_noise.relative_sigma": [0.2]}})");
  EXPECT_EQ(error_of([&] { expand_points(unlisted); }),
            "exp.json: /sweep/effects.estimate_noise.relative_sigma/0: expected the effect estimate_noise to be "
            "listed in effects, got a configuration without it");
}

TEST(ExperimentSchema, EffectsAreListedOnceEach) {
  EXPECT_EQ(error_of([] { parse(R"({"effects": ["compositing", {"name": "compositing"}]})"); }),
            "exp.json: /effects/1/name: expected each effect listed once, got \"compositing\" again");
}

TEST(SetOption, ValuesSplitAtCommasOutsideBracketsAndStrings) {
  const SetOption a = parse_set_option("cluster.devices=3,4,5");
  EXPECT_EQ(a.key, "cluster.devices");
  EXPECT_EQ(Json(a.values).dump(), "[3,4,5]");
  const SetOption b = parse_set_option("scene.volume=[512,512,256]");
  EXPECT_EQ(Json(b.values).dump(), "[[512,512,256]]");
  const SetOption c = parse_set_option("policy.variant=standard,cluster-no-split");
  EXPECT_EQ(Json(c.values).dump(), R"(["standard","cluster-no-split"])");
  const SetOption d = parse_set_option(R"(costs.trace="a,b.trace")");
  EXPECT_EQ(Json(d.values).dump(), R"(["a,b.trace"])");
  const SetOption e = parse_set_option(R"(effects=["image_transfer",{"name":"compositing"}],[])");
  EXPECT_EQ(e.values.size(), 2u);
}

TEST(SetOption, AnEmptyValueIsRefused) {
  EXPECT_EQ(error_of([] { parse_set_option("cluster.devices=3,,5"); }),
            "--set cluster.devices: expected a value after = (values are separated by commas), got an empty value");
}

TEST(SetOption, SeveralValuesOnAnUnsweptKeyAddAnAxisAfterTheFilesAxes) {
  Experiment e = parse(R"({"sweep": {"cluster.devices": [4, 8]}})");
  apply_set(e, parse_set_option("seed=1,2,3"));
  const auto points = expand_points(e);
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[1].config.seed, 2u);
  EXPECT_EQ(points[1].config.cluster.devices, 4);
  EXPECT_EQ(points[3].config.cluster.devices, 8);
}

TEST(SetOption, ValuesOnASweptKeyReplaceThatAxis) {
  Experiment e = parse(R"({"sweep": {"cluster.devices": [4, 8]}})");
  apply_set(e, parse_set_option("cluster.devices=3,5,7"));
  const auto points = expand_points(e);
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[2].config.cluster.devices, 7);
  EXPECT_EQ(points[2].params.dump(), R"({"cluster.devices":7})");
}

TEST(SetOption, AnOverrideWinsOverTheFile) {
  Experiment e = parse(R"({"scene": {"brick_size": 128}})");
  apply_set(e, parse_set_option("scene.brick_size=256"));
  EXPECT_EQ(expand_points(e)[0].config.scene.brick_size, 256);
}

TEST(ExperimentSchema, ATracePathIsRelativeToTheExperimentFile) {
  const Experiment e = parse(R"({"costs": {"trace": "../data/paper.trace"}})", "experiments");
  EXPECT_EQ(e.base.costs.trace_path, "data/paper.trace");
  // The point that reads the trace names the path it looked for.
  Experiment s = parse(R"({"costs": {"source": "trace"}})", "experiments");
  apply_set(s, parse_set_option("costs.trace=data/other.trace"));
  EXPECT_NE(error_of([&] { expand_points(s); }).find("\"data/other.trace\" (no such file)"), std::string::npos)
      << "--set paths are relative to the working directory";
}

TEST(ExperimentSchema, ACostKeyThatNoPointReadsIsRefusedAtWhereItWasWritten) {
  Experiment e = parse("{}");
  apply_set(e, parse_set_option("costs.trace=some.bytrace"));
  EXPECT_EQ(error_of([&] { expand_points(e); }),
            "--set costs.trace: expected costs.source \"trace\" or \"content\" at some point to read it (--set "
            "costs.source=trace), got costs.source \"model\" at every point, which does not read costs.trace");
  const Experiment f =
      parse(R"({"costs": {"trace": "t.bytrace"}, "sweep": {"costs.source": ["model", "closed_form"]}})");
  EXPECT_EQ(error_of([&] { expand_points(f); }),
            "exp.json: /costs/trace: expected costs.source \"trace\" or \"content\" at some point to read it (--set "
            "costs.source=trace), got costs.source \"closed_form\" or \"model\" at every point, which does not read "
            "costs.trace");
  // One point that reads it is enough (here it then fails because the file is missing, not because it is unread).
  const Experiment g = parse(R"({"costs": {"trace": "t.bytrace"}, "sweep": {"costs.source": ["model", "trace"]}})");
  EXPECT_NE(error_of([&] { expand_points(g); }).find("(no such file)"), std::string::npos);
  // The closed form counts no rays, so it reads no ray grid; the content rung alone reads the opacity grid's cells.
  Experiment h = parse(R"({"costs": {"source": "closed_form", "subsample": 4}})");
  EXPECT_EQ(error_of([&] { expand_points(h); }),
            "exp.json: /costs/subsample: expected costs.source \"model\" or \"content\" at some point to read it "
            "(--set costs.source=model), got costs.source \"closed_form\" at every point, which does not read "
            "costs.subsample");
  EXPECT_NE(error_of([] { expand_points(parse(R"({"costs": {"cell": 8}})")); }).find("/costs/cell: expected"),
            std::string::npos);
  EXPECT_EQ(expand_points(parse(R"({"costs": {"source": "closed_form", "alpha": 1e-6, "gamma": 0.01}})")).size(), 1u);
  EXPECT_EQ(expand_points(parse(R"({"costs": {"subsample": 4}, "sweep": {"costs.source": ["closed_form", "model"]}})"))
                .size(),
            2u)
      << "a key that some point reads is accepted where the others ignore it";
}

TEST(ExperimentSchema, APolicyKeyThatABaselineDoesNotReadIsRefused) {
  Experiment e = parse(R"({"policy": {"baseline": "lpt"}})");
  apply_set(e, parse_set_option("policy.r_ms=1"));
  EXPECT_EQ(
      error_of([&] { expand_points(e); }),
      "--set policy.r_ms: expected policy.baseline \"none\" at some point to read it (--set policy.baseline=none), "
      "got policy.baseline \"lpt\" at every point, which does not read policy.r_ms");
  EXPECT_NE(error_of([] {
              expand_points(parse(R"({"policy": {"equalizer_damping": 0.9}})"));
            }).find("exp.json: /policy/equalizer_damping: expected policy.baseline \"equalizer\""),
            std::string::npos);
  EXPECT_NE(
      error_of([] {
        expand_points(parse(R"({"policy": {"variant": "no-split"}, "sweep": {"policy.baseline": ["lpt", "random"]}})"));
      }).find("got policy.baseline \"lpt\" or \"random\" at every point"),
      std::string::npos);
  // Replicated shares the paper's distribution, which the variant chooses; the equalizer reads its damping.
  EXPECT_EQ(expand_points(parse(R"({"policy": {"baseline": "replicated", "variant": "no-redundancy"}})")).size(), 1u);
  EXPECT_EQ(expand_points(parse(R"({"policy": {"baseline": "equalizer", "equalizer_damping": 0.9}})")).size(), 1u);
  EXPECT_EQ(expand_points(parse(R"({"policy": {"r_ms": 1}, "sweep": {"policy.baseline": ["lpt", "none"]}})")).size(),
            2u);
}

TEST(ExperimentSchema, ASweepListingAValueTwiceIsRefusedAtTheSecond) {
  const Experiment f = parse(R"({"sweep": {"cluster.devices": [2, 4, 2]}})");
  EXPECT_EQ(error_of([&] { expand_points(f); }),
            "exp.json: /sweep/cluster.devices/2: expected values that differ (cluster.devices lists 2 twice), got 2");
  // On the command line the likely cause is a list value without its brackets.
  Experiment e = parse("{}");
  apply_set(e, parse_set_option("scene.volume=1024,1024,512"));
  EXPECT_EQ(error_of([&] { expand_points(e); }),
            "--set scene.volume: expected values that differ (scene.volume lists 1024 twice; one list value is "
            "written in brackets, [A,B,C]), got 1024");
  Experiment ok = parse("{}");
  apply_set(ok, parse_set_option("scene.volume=[1024,1024,512]"));
  EXPECT_EQ(expand_points(ok).size(), 1u);
}

TEST(ExperimentSchema, SpeedsWithoutTheDeviceSpeedsEffectAreRefused) {
  const Experiment e = parse(R"({"cluster": {"devices": 2, "speeds": [1, 2]}})");
  EXPECT_EQ(error_of([&] { expand_points(e); }),
            "exp.json: /cluster/speeds: expected the device_speeds effect in effects when speeds are given, got "
            "speeds without it");
}

TEST(ExperimentSchema, TooLittleMemoryForEveryBrickNeedsBrickUpload) {
  // 1024³ in 352³ bricks: 27 bricks, 10 per 1 GiB device: 2 devices hold 20. 14 each would need 14 × 354³ × 2
  // bytes = 1184.6 MiB above the 128 MiB reserve: 1313 MiB (by hand).
  const Experiment e = parse(R"({"cluster": {"devices": 2}})");
  EXPECT_EQ(error_of([&] { expand_points(e); }),
            "exp.json: /cluster/memory_mib: expected room for each of the 27 bricks at least once (or the "
            "brick_upload effect), got room for 20 on 2 devices (cluster.memory_mib: the default, which no file, "
            "sweep or --set writes; --set cluster.memory_mib=1313 or more, more devices or the brick_upload effect)");
  const Experiment upload = parse(R"({"cluster": {"devices": 2}, "effects": ["brick_upload"]})");
  EXPECT_EQ(expand_points(upload).size(), 1u);
}

TEST(ExperimentSchema, APerDeviceMemoryListMustMatchTheDeviceCount) {
  const Experiment e = parse(R"({"cluster": {"devices": 4, "memory_mib": [1024, 2048]}})");
  EXPECT_EQ(error_of([&] { expand_points(e); }),
            "exp.json: /cluster/memory_mib: expected one memory size or 4 (one per device), got 2");
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ExperimentSchema, TheContentRungReadsItsVolumeTransferFunctionAndTerminationFromTheTracesHeader) {
  const std::string data = std::string(BRICKYARD_SOURCE_DIR) + "/data";
  const Experiment e = parse(R"({"policy": {"max_depth": 3}, "camera": {"frames": 2},
                                 "costs": {"source": "content", "trace": "trace-352.bytrace"}})",
                             data);
  const std::vector<Point> points = expand_points(e);
  ASSERT_EQ(points.size(), 1u);
  const auto& content = points[0].config.costs.content;
  ASSERT_NE(content, nullptr);
  EXPECT_NE(content->key.find("synthetic:shells seed=1"), std::string::npos) << content->key;
  EXPECT_EQ(content->ert_opacity, 0.99);          // the header's renderer line: "ert 0.99"
  EXPECT_EQ(content->opacity.size(), 256u);       // the ct table
  EXPECT_EQ(content->opacity[0], 0.0);            // ct is transparent at 0
  EXPECT_EQ(content->value(0, 0, 0), 0.0);        // the shells volume's corner is empty space
  EXPECT_GT(content->value(512, 512, 512), 0.3);  // its core is dense
  EXPECT_NE(error_of([] { expand_points(parse(R"({"costs": {"source": "content"}})")); }).find("/costs/trace"),
            std::string::npos);
  EXPECT_NE(
      error_of([] { expand_points(parse(R"({"costs": {"source": "model", "delta": 0.001}})")); }).find("costs.delta"),
      std::string::npos);
}

TEST(ExperimentSchema, ThePointsOfOneExpansionShareOneContentVolumeAndAnotherExpansionBuildsItsOwn) {
  const std::string data = std::string(BRICKYARD_SOURCE_DIR) + "/data";
  const Experiment e = parse(R"({"policy": {"max_depth": 3}, "camera": {"frames": 2},
                                 "costs": {"source": "content", "trace": "trace-352.bytrace"},
                                 "sweep": {"cluster.devices": [4, 8]}})",
                             data);
  const std::vector<Point> points = expand_points(e);
  ASSERT_EQ(points.size(), 2u);
  ASSERT_NE(points[0].config.costs.content, nullptr);
  EXPECT_EQ(points[0].config.costs.content.get(), points[1].config.costs.content.get());
  // Nothing is kept between expansions (no process-wide cache): a second one builds its own, the same volume.
  const std::vector<Point> again = expand_points(e);
  ASSERT_EQ(again.size(), 2u);
  EXPECT_NE(again[0].config.costs.content.get(), points[0].config.costs.content.get());
  EXPECT_EQ(again[0].config.costs.content.get(), again[1].config.costs.content.get());
  EXPECT_EQ(again[0].config.costs.content->key, points[0].config.costs.content->key);
}

TEST(ExperimentSchema, EveryKeyIsDocumentedInTheReadme) {
  const std::string readme = slurp(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/README.md");
  ASSERT_FALSE(readme.empty());
  for (const auto& key : schema_keys()) EXPECT_NE(readme.find("`" + key + "`"), std::string::npos) << key;
}

TEST(ExperimentSchema, TheReadmesDefaultConfigurationIsTheStructsDefaults) {
  const std::string readme = slurp(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/README.md");
  const std::string marker = "<!-- defaults -->\n```json\n";
  const auto start = readme.find(marker);
  ASSERT_NE(start, std::string::npos);
  const auto begin = start + marker.size();
  const auto end = readme.find("```", begin);
  const Json documented = Json::parse(readme.substr(begin, end - begin));
  EXPECT_EQ(documented, config_to_json(SimConfig{})) << "update experiments/README.md to:\n"
                                                     << config_to_json(SimConfig{}).dump(2);
}

const std::vector<std::string> kShipped{"table1", "scaling", "variants", "bricksize", "hetero", "network", "scale"};

class ShippedExperiment : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedExperiment, LoadsAndExpandsWithoutError) {
  const Experiment e = load_experiment(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/" + GetParam() + ".json");
  EXPECT_EQ(e.name, GetParam());
  EXPECT_FALSE(e.description.empty());
  EXPECT_GE(expand_points(e).size(), 1u);
}

INSTANTIATE_TEST_SUITE_P(ExperimentSchema, ShippedExperiment, ::testing::ValuesIn(kShipped));

TEST(ExperimentSchema, Table1IsThePapersSetupCrossingSixVariantsWithFourAndEightDevices) {
  const Experiment e = load_experiment(std::string(BRICKYARD_SOURCE_DIR) + "/experiments/table1.json");
  EXPECT_EQ(e.compare, "table1");
  const auto points = expand_points(e);
  ASSERT_EQ(points.size(), 12u);
  std::set<std::pair<PolicyVariant, int>> cells;
  for (const auto& p : points) {
    const SimConfig& c = p.config;
    cells.emplace(c.policy.variant, c.cluster.devices);
    EXPECT_EQ(c.scene.volume, (Extent3{1024, 1024, 1024}));
    EXPECT_EQ(c.scene.voxel_bytes, 2);
    EXPECT_EQ(c.scene.brick_size, 352);
    EXPECT_EQ(c.scene.image_width, 1024);
    EXPECT_EQ(c.scene.image_height, 1024);
    EXPECT_EQ(c.camera.frames, 5000);
    const BrickGrid grid(c.scene.volume, c.scene.brick_size);
    ASSERT_EQ(c.cluster.memory_mib.size(), 1u);
    EXPECT_EQ(bricks_per_device(mib(c.cluster.memory_mib[0]), mib(c.cluster.reserve_mib), grid.max_device_bytes(2)),
              10);
  }
  EXPECT_EQ(cells.size(), 12u);
}

std::vector<std::uint64_t> seeds_of_text(const char* text) {
  const std::vector<Point> points = expand_points(parse(text));
  return points.at(0).camera_seeds;
}

TEST(ExperimentSchema, CameraSeedsAsACountRunTheSeedsFromCameraSeedOn) {
  EXPECT_EQ(seeds_of_text(R"({"camera": {"seeds": 3, "seed": 7}})"), (std::vector<std::uint64_t>{7, 8, 9}));
  EXPECT_EQ(seeds_of_text("{}"), (std::vector<std::uint64_t>{1}));
}

TEST(ExperimentSchema, CameraSeedsAsAListRunThoseSeeds) {
  EXPECT_EQ(seeds_of_text(R"({"camera": {"seeds": [5, 2, 11]}})"), (std::vector<std::uint64_t>{5, 2, 11}));
  const Experiment e = parse(R"({"camera": {"seeds": [5, 2, 11]}})");
  EXPECT_EQ(config_to_json(e.base)["camera"]["seeds"], Json({5, 2, 11}));
}

TEST(ExperimentSchema, BadCameraSeedsAreRefusedAtTheirPointer) {
  EXPECT_NE(error_of([] {
              (void)expand_points(parse(R"({"camera": {"seeds": 0}})"));
            }).find("/camera/seeds: expected an integer in [1, 1000]"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              (void)expand_points(parse(R"({"camera": {"seeds": [1, 2, 1]}})"));
            }).find("/camera/seeds/2: expected a seed not listed before"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              (void)expand_points(parse(R"({"camera": {"seeds": []}})"));
            }).find("/camera/seeds: expected a count in [1, 1000]"),
            std::string::npos);
  // The count runs past the largest seed.
  EXPECT_NE(error_of([] {
              (void)expand_points(parse(R"({"camera": {"seed": 9223372036854775807, "seeds": 2}})"));
            }).find("/camera/seeds: expected at most 1 seeds"),
            std::string::npos);
}

}  // namespace
}  // namespace brickyard
