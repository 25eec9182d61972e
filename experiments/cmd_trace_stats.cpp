// brickyard trace-stats: the regime a trace puts the paper's mechanisms in, beside the paper's own.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>

#include "core/trace.hpp"
#include "core/trace_stats.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/table1.hpp"
#include "sim/cost_presets.hpp"

namespace brickyard {

namespace {

Json spread_json(const Spread& s) {
  return Json{{"p5", s.p5}, {"median", s.median}, {"p95", s.p95}, {"mean", s.mean}, {"count", s.count}};
}

// The paper's regime, from what it states: Standard at 8 devices renders for 55.5 ms with 352³ bricks (Table 1), so a
// device holds at least 8 × 55.5 ms of the frame's work and its 27 bricks cost about 16.4 ms each (a lower bound: the
// maximum device time is at least the mean); with 256³ bricks it renders for 73 ms (the text under Table 1), so its
// 64 bricks cost about 9.1 ms each on the same image and GPU. r = 5 ms (Sec. 5.1). The per-job overhead of a GTX 285
// is not stated: the gtx285 preset assumes 0.2 ms (sim/cost_presets.hpp). A trace of 256³ bricks is set beside the
// paper's 256³ bricks, any other beside its 352³ ones (the paper states no other size).
struct PaperRegime {
  int brick_size;
  double brick_ms;
  double r_ms;
  double overhead_ms;
};
PaperRegime paper_regime(std::int64_t brick_size) {
  const CostModelSpec gtx = cost_model_spec(CostModelPreset::gtx285);
  if (brick_size == 256) return {256, kPaperStandard256Ms8 * 8 / 64, gtx.r_ms, gtx.coefficients.gamma};
  return {352, table1_paper().front().paper_ms_8 * 8 / 27, gtx.r_ms, gtx.coefficients.gamma};
}

}  // namespace

int cmd_trace_stats(int argc, char** argv) {
  po::options_description options("options");
  const CostModelSpec fitted = cost_model_spec(CostModelPreset::fitted);
  // clang-format off
  options.add_options()
      ("trace", po::value<std::string>()->required(), "the trace to describe")
      ("overhead-us", po::value<double>()->default_value(kFittedGpuJobOverheadNs / 1000, number_text(kFittedGpuJobOverheadNs / 1000)),
       "the per-job launch overhead of the GPU that measured the trace, in microseconds (brickyard_gpu_speed "
       "measures it; the default is the H100 of the committed traces)")
      ("r-ms", po::value<double>()->default_value(fitted.r_ms, number_text(fitted.r_ms)),
       "Eq. 2's r on that GPU, in ms (default: the fitted preset's, 50 x the overhead)")
      ("json", "print the result as one JSON document on stdout");
  // clang-format on
  const CommandSpec spec{"trace-stats", "--trace FILE [--overhead-us US] [--r-ms R] [--json]",
                         "Describes the regime of a trace: per frame, how much the whole bricks' costs differ "
                         "(coefficient of variation, cheapest and costliest against the mean, the costliest "
                         "brick's share of the frame); what the two halves of a split box cost against their "
                         "parent, per depth; a brick's cost against the per-job overhead and against r, beside the "
                         "paper's (GTX 285, r = 5 ms: 16.4 ms bricks of 352^3, 9.1 ms of 256^3; a trace of 256^3 "
                         "bricks is set beside the paper's 256^3, any other beside its 352^3); and the image size that "
                         "would give the trace's bricks the paper's multiple of the overhead."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, nullptr, argc, argv, vm)) return 0;
  const std::string path = vm["trace"].as<std::string>();
  const double overhead_ms = option_number(vm, "overhead-us", 0, true) / 1000;
  const double r_ms = option_number(vm, "r-ms", 0, true);
  Trace trace;
  try {
    trace = read_trace(path);
  } catch (const TraceError& e) {
    throw InputError(e.what());
  }
  if (trace.frames < 1) throw InputError(path + ": expected a trace with frames, got none");
  const TraceStats s = trace_stats(trace);
  const PaperRegime paper = paper_regime(trace.header.brick_size);
  const double paper_multiple = paper.brick_ms / paper.overhead_ms;
  // A brick's cost grows with its rays, about the image's pixels, above the fixed per-job part: the pixel factor k
  // at which overhead + (brick − overhead)·k = paper_multiple · overhead.
  const double variable_ms = s.mean_brick_ms - overhead_ms;
  const double pixel_factor = variable_ms > 0 ? (paper_multiple - 1) * overhead_ms / variable_ms : NAN;
  const double side = trace.header.image_width * std::sqrt(pixel_factor);

  std::fprintf(stderr, "brickyard trace-stats: %s (%s, %d frames, %d bricks of %lld^3, image %dx%d)\n", path.c_str(),
               trace.header.gpu.c_str(), s.frames, s.bricks, static_cast<long long>(trace.header.brick_size),
               trace.header.image_width, trace.header.image_height);
  std::fprintf(stderr, "  whole bricks: mean %.4f ms, frame %.3f ms\n", s.mean_brick_ms, s.mean_frame_ms);
  TextTable table({"per frame, over the whole bricks", "p5", "median", "p95"});
  const auto row = [&](const char* name, const Spread& v) {
    table.add_row({name, fixed(v.p5, 3), fixed(v.median, 3), fixed(v.p95, 3)});
  };
  row("coefficient of variation", s.brick_cv);
  row("cheapest / mean", s.cheapest_over_mean);
  row("costliest / mean", s.costliest_over_mean);
  row("costliest / frame", s.costliest_share);
  for (const SplitLevelStats& l : s.split) {
    const std::string name = "halves / parent, depth " + std::to_string(l.depth);
    table.add_row({name, fixed(l.halves_over_parent.p5, 3), fixed(l.halves_over_parent.median, 3),
                   fixed(l.halves_over_parent.p95, 3)});
  }
  table.print(std::cerr);
  std::fprintf(stderr,
               "  brick / per-job overhead: %.1f (overhead %.2f us); paper about %.0f (%d^3 bricks of %.1f ms, an "
               "assumed %.1f ms overhead)\n",
               s.mean_brick_ms / overhead_ms, overhead_ms * 1000, paper_multiple, paper.brick_size, paper.brick_ms,
               paper.overhead_ms);
  std::fprintf(stderr, "  brick / r: %.2f (r %.4g ms); paper about %.1f (r %.4g ms)\n", s.mean_brick_ms / r_ms, r_ms,
               paper.brick_ms / paper.r_ms, paper.r_ms);
  std::fprintf(stderr, "  the paper's brick / overhead needs about %.1fx the pixels: an image of about %.0f^2\n",
               pixel_factor, side);

  if (vm.count("json") != 0) {
    Json split = Json::array();
    for (const SplitLevelStats& l : s.split) {
      split.push_back(Json{{"depth", l.depth}, {"halves_over_parent", spread_json(l.halves_over_parent)}});
    }
    print_json(
        Json{{"trace", path},
             {"gpu", trace.header.gpu},
             {"frames", s.frames},
             {"bricks", s.bricks},
             {"image", {trace.header.image_width, trace.header.image_height}},
             {"mean_brick_ms", s.mean_brick_ms},
             {"mean_frame_ms", s.mean_frame_ms},
             {"brick_cv", spread_json(s.brick_cv)},
             {"cheapest_over_mean", spread_json(s.cheapest_over_mean)},
             {"costliest_over_mean", spread_json(s.costliest_over_mean)},
             {"costliest_share", spread_json(s.costliest_share)},
             {"split", split},
             {"overhead_ms", overhead_ms},
             {"r_ms", r_ms},
             {"brick_over_overhead", s.mean_brick_ms / overhead_ms},
             {"brick_over_r", s.mean_brick_ms / r_ms},
             {"paper",
              {{"brick_size", paper.brick_size},
               {"brick_ms", paper.brick_ms},
               {"r_ms", paper.r_ms},
               {"overhead_ms_assumed", paper.overhead_ms},
               {"brick_over_overhead", paper_multiple},
               {"brick_over_r", paper.brick_ms / paper.r_ms}}},
             {"pixel_factor_for_paper_multiple", std::isfinite(pixel_factor) ? Json(pixel_factor) : Json(nullptr)},
             {"image_side_for_paper_multiple", std::isfinite(side) ? Json(side) : Json(nullptr)}});
  }
  return 0;
}

}  // namespace brickyard
