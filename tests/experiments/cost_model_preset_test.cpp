// costs.model: the fitted preset by default, gtx285 on request, explicit coefficients and r over either whatever the
// order they are written in, what the results record, and one line for a name that is no preset.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "experiments/config.hpp"

namespace brickyard {
namespace {

using testing::expect_input_error;
using testing::parse_stdout;
using testing::read_file;
using testing::run_brickyard;
using testing::TempDir;

SimConfig only_point(const char* text, const std::vector<std::string>& sets = {}) {
  Experiment e = parse_experiment(Json::parse(text), "exp.json", "");
  for (const auto& s : sets) apply_set(e, parse_set_option(s));
  const std::vector<Point> points = expand_points(e);
  EXPECT_EQ(points.size(), 1u);
  return points.front().config;
}

TEST(CostModelPreset, AnExperimentWithoutCostsModelUsesTheFittedCoefficientsAndR) {
  const SimConfig c = only_point("{}");
  const CostModelSpec fitted = cost_model_spec(CostModelPreset::fitted);
  EXPECT_EQ(c.costs.model, CostModelPreset::fitted);
  EXPECT_EQ(c.costs.coefficients.alpha, fitted.coefficients.alpha);
  EXPECT_EQ(c.costs.coefficients.beta, fitted.coefficients.beta);
  EXPECT_EQ(c.costs.coefficients.gamma, fitted.coefficients.gamma);
  EXPECT_EQ(c.policy.r_ms, fitted.r_ms);
  EXPECT_NE(fitted.coefficients.alpha, cost_model_spec(CostModelPreset::gtx285).coefficients.alpha);
}

TEST(CostModelPreset, Gtx285IsThePapersHandChosenModelWithRFiveMilliseconds) {
  const SimConfig c = only_point(R"({"costs": {"model": "gtx285"}})");
  EXPECT_EQ(c.costs.model, CostModelPreset::gtx285);
  EXPECT_EQ(c.costs.coefficients.alpha, 1e-6);
  EXPECT_EQ(c.costs.coefficients.beta, 1e-5);
  EXPECT_EQ(c.costs.coefficients.gamma, 0.2);
  EXPECT_EQ(c.policy.r_ms, 5.0);
}

TEST(CostModelPreset, Fitted2704IsTheFitToThe2704TraceWithTheSameR) {
  // sim/cost_presets.hpp: the H100's fit at 2704² (calibration_preset_test.cpp checks it against calibrate).
  const SimConfig c = only_point(R"({"costs": {"model": "fitted-2704"}})");
  EXPECT_EQ(c.costs.model, CostModelPreset::fitted_2704);
  EXPECT_EQ(c.costs.coefficients.alpha, 2.3615e-9);
  EXPECT_EQ(c.costs.coefficients.beta, 0.0);
  EXPECT_EQ(c.costs.coefficients.gamma, 2.7162e-2);
  EXPECT_EQ(c.policy.r_ms, cost_model_spec(CostModelPreset::fitted).r_ms);
}

TEST(CostModelPreset, UseCostModelSetsThePresetTheCoefficientsAndR) {
  SimConfig c;
  c.costs.coefficients = {.alpha = 7, .beta = 8, .gamma = 9};
  c.policy.r_ms = 10;
  use_cost_model(c, CostModelPreset::gtx285);
  EXPECT_EQ(config_to_json(c), config_to_json(only_point(R"({"costs": {"model": "gtx285"}})")));
}

struct Precedence {
  const char* name;
  const char* file;
  std::vector<std::string> sets;
  friend void PrintTo(const Precedence& p, std::ostream* os) { *os << p.name; }
};

class ExplicitKeysWin : public ::testing::TestWithParam<Precedence> {};

// In every case the preset is gtx285 and gamma and r are written explicitly: alpha and beta come from the preset,
// gamma = 0 and r = 1 from the explicit keys.
TEST_P(ExplicitKeysWin, OverThePresetWhereverAndInWhateverOrderTheyAreWritten) {
  const SimConfig c = only_point(GetParam().file, GetParam().sets);
  EXPECT_EQ(c.costs.model, CostModelPreset::gtx285);
  EXPECT_EQ(c.costs.coefficients.alpha, 1e-6);
  EXPECT_EQ(c.costs.coefficients.beta, 1e-5);
  EXPECT_EQ(c.costs.coefficients.gamma, 0.0);
  EXPECT_EQ(c.policy.r_ms, 1.0);
}

INSTANTIATE_TEST_SUITE_P(
    CostModelPreset, ExplicitKeysWin,
    ::testing::Values(
        Precedence{"PresetFirstInTheFile", R"({"costs": {"model": "gtx285", "gamma": 0}, "policy": {"r_ms": 1}})", {}},
        Precedence{"PresetLastInTheFile", R"({"policy": {"r_ms": 1}, "costs": {"gamma": 0, "model": "gtx285"}})", {}},
        Precedence{"PresetAsDottedKeysAfterTheValues",
                   R"({"costs": {"gamma": 0}, "policy": {"r_ms": 1}})",
                   {"costs.model=gtx285"}},
        Precedence{"PresetSwept",
                   R"({"costs": {"gamma": 0}, "policy": {"r_ms": 1}, "sweep": {"costs.model": ["gtx285"]}})",
                   {}},
        Precedence{
            "PresetInTheFileValuesBySet", R"({"costs": {"model": "gtx285"}})", {"costs.gamma=0", "policy.r_ms=1"}},
        Precedence{"ValuesBySetBeforeThePresetBySet", "{}", {"costs.gamma=0", "policy.r_ms=1", "costs.model=gtx285"}},
        Precedence{"PresetBySetBeforeTheValuesBySet", "{}", {"costs.model=gtx285", "costs.gamma=0", "policy.r_ms=1"}},
        Precedence{"ValuesSweptPresetInTheFile",
                   R"({"costs": {"model": "gtx285"}, "sweep": {"costs.gamma": [0], "policy.r_ms": [1]}})",
                   {}},
        Precedence{"PresetSweptAfterTheValuesSwept",
                   R"({"sweep": {"costs.gamma": [0], "policy.r_ms": [1], "costs.model": ["gtx285"]}})",
                   {}}),
    [](const ::testing::TestParamInfo<Precedence>& p) { return std::string(p.param.name); });

TEST(CostModelPreset, ASweptPresetKeepsTheExplicitValuesInEveryPoint) {
  const Experiment e = parse_experiment(
      Json::parse(R"({"costs": {"alpha": 2e-6}, "sweep": {"costs.model": ["fitted", "gtx285"]}})"), "exp.json", "");
  const std::vector<Point> p = expand_points(e);
  ASSERT_EQ(p.size(), 2u);
  for (const Point& point : p) EXPECT_EQ(point.config.costs.coefficients.alpha, 2e-6);
  EXPECT_EQ(p[0].config.costs.coefficients.gamma, cost_model_spec(CostModelPreset::fitted).coefficients.gamma);
  EXPECT_EQ(p[0].config.policy.r_ms, cost_model_spec(CostModelPreset::fitted).r_ms);
  EXPECT_EQ(p[1].config.costs.coefficients.gamma, 0.2);
  EXPECT_EQ(p[1].config.policy.r_ms, 5.0);
}

// The binary, on a tiny scene: 64³ voxels in 32³ bricks, a 32² image, 3 frames, 2 devices.
using json = nlohmann::ordered_json;

json tiny() {
  return json::parse(R"({"scene": {"volume": 64, "brick_size": 32, "image": [32, 32]},
                         "cluster": {"devices": 2, "memory_mib": 1, "reserve_mib": 0}, "camera": {"frames": 3}})");
}

json run_summary(const TempDir& dir, const json& experiment, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"run", dir.write("exp.json", experiment.dump()), "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  return parse_stdout<json>(run_brickyard(args));
}

TEST(CostModelPreset, TheSummaryAndConfigJsonRecordThePresetAndTheValuesThePointRanWith) {
  TempDir dir;
  const std::string out = (dir.path() / "result").string();
  const json s = run_summary(dir, tiny(), {"--set", "costs.model=gtx285", "--set", "costs.gamma=0", "--out", out});
  const json& point = s["points"][0];
  // Also the ray grid the model traced (the default, 32) and the rung label built from it.
  EXPECT_EQ(point["costs"], json({{"source", "model"},
                                  {"model", "gtx285"},
                                  {"alpha", 1e-6},
                                  {"beta", 1e-5},
                                  {"gamma", 0.0},
                                  {"subsample", 32},
                                  {"rung", "model 32"}}));
  EXPECT_EQ(point["r_ms"], 5.0);
  const json config = json::parse(read_file(out + "/config.json"))["points"][0]["config"];
  EXPECT_EQ(config["costs"]["model"], "gtx285");
  EXPECT_EQ(config["costs"]["gamma"], 0.0);
  EXPECT_EQ(config["policy"]["r_ms"], 5.0);
  // The recorded configuration runs again as itself: its explicit gamma stays 0 under its preset.
  EXPECT_EQ(only_point(config.dump().c_str()).costs.coefficients.gamma, 0.0);

  const json fitted = run_summary(dir, tiny())["points"][0];
  const CostModelSpec spec = cost_model_spec(CostModelPreset::fitted);
  EXPECT_EQ(fitted["costs"]["model"], "fitted");
  EXPECT_EQ(fitted["costs"]["alpha"], spec.coefficients.alpha);
  EXPECT_EQ(fitted["r_ms"], spec.r_ms);
}

TEST(CostModelPreset, ThePresetsValuesReachTheSimulator) {
  TempDir dir;
  const auto mean_max = [&](const std::vector<std::string>& sets) {
    std::vector<std::string> extra;
    for (const auto& s : sets) extra.insert(extra.end(), {"--set", s});
    return run_summary(dir, tiny(), extra)["points"][0]["metrics"]["mean_max_render_ms"].get<double>();
  };
  const double gtx285 = mean_max({"costs.model=gtx285"});
  EXPECT_EQ(gtx285, mean_max({"costs.alpha=1e-6", "costs.beta=1e-5", "costs.gamma=0.2", "policy.r_ms=5"}));
  EXPECT_NE(gtx285, mean_max({}));
}

TEST(CostModelPreset, AnUnknownPresetIsOneLineNamingTheKey) {
  TempDir dir;
  json e = tiny();
  e["costs"] = {{"model", "gtx280"}};
  const std::string file = dir.write("exp.json", e.dump());
  EXPECT_EQ(expect_input_error(run_brickyard({"run", file, "--json"})),
            file + ": /costs/model: expected one of fitted, fitted-2704, gtx285, got \"gtx280\"");
  EXPECT_EQ(
      expect_input_error(run_brickyard({"run", dir.write("ok.json", tiny().dump()), "--set", "costs.model=h200"})),
      "--set costs.model: expected one of fitted, fitted-2704, gtx285, got \"h200\"");
}

}  // namespace
}  // namespace brickyard
