// brickyard trace-encode: a trace rewritten with another cost encoding, and what that costs in precision.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/trace.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/gpu_scene_options.hpp"
#include "experiments/results.hpp"

namespace brickyard {

namespace {

// |decoded/original − 1| over the positive costs; a cost of 0 must stay 0 (counted, not in the spread).
struct EncodingLoss {
  std::size_t costs{0}, zeros{0};
  double max{0}, median{0}, mean{0};
};

EncodingLoss encoding_loss(const std::vector<float>& original, const std::vector<float>& decoded,
                           const std::string& out) {
  EncodingLoss loss;
  loss.costs = original.size();
  std::vector<double> errors;
  errors.reserve(original.size());
  for (std::size_t i = 0; i < original.size(); ++i) {
    if (original[i] == 0) {
      if (decoded[i] != 0) throw std::logic_error(out + ": a cost of 0 was written as " + std::to_string(decoded[i]));
      ++loss.zeros;
      continue;
    }
    errors.push_back(std::abs(static_cast<double>(decoded[i]) / original[i] - 1));
  }
  if (errors.empty()) return loss;
  for (const double e : errors) loss.mean += e;
  loss.mean /= static_cast<double>(errors.size());
  loss.max = *std::max_element(errors.begin(), errors.end());
  const auto mid = errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2);
  std::nth_element(errors.begin(), mid, errors.end());
  loss.median = *mid;
  if (errors.size() % 2 == 0) loss.median = (loss.median + *std::max_element(errors.begin(), mid)) / 2;
  return loss;
}

std::string percent(double fraction) { return fixed(100 * fraction, 4) + "%"; }

}  // namespace

int cmd_trace_encode(int argc, char** argv) {
  po::options_description options("options");
  // clang-format off
  options.add_options()
      ("in", po::value<std::string>(), "the trace to convert (any encoding)")
      ("encoding", po::value<std::string>(),
       "the cost encoding to write: log8 (one byte a cost: 255 steps in log space over this file's range of positive "
       "costs, relative rounding <= exp(step/2) - 1), float16 (relative rounding <= 2^-11) or float32 (exact)")
      ("out", po::value<std::string>(), "the trace file to write")
      ("force", "overwrite an existing --out")
      ("json", "print the loss of precision as one JSON document on stdout");
  // clang-format on
  po::positional_options_description positional;
  positional.add("in", 1);
  const CommandSpec spec{"trace-encode", "IN --encoding log8|float16|float32 --out OUT [--force] [--json]",
                         "Rewrites the trace IN with another cost encoding into OUT: the same header (plus an "
                         "encoded_from line naming IN and its encoding), boxes and poses. It reads OUT back and "
                         "prints the loss of precision against IN: per positive cost, the max, median and mean of "
                         "|decoded/original - 1| (a cost of 0 stays 0). log8 quarters a float32 trace; "
                         "`brickyard trace` does not write it, since its range is the whole capture's."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, &positional, argc, argv, vm)) return 0;
  if (vm.count("in") == 0) throw InputError("brickyard trace-encode: expected a trace file IN (see --help)");
  if (vm.count("encoding") == 0) {
    throw InputError("brickyard trace-encode: expected --encoding log8, float16 or float32 (see --help)");
  }
  if (vm.count("out") == 0) throw InputError("brickyard trace-encode: expected --out FILE (see --help)");
  const std::string in = vm["in"].as<std::string>();
  const std::string out = vm["out"].as<std::string>();
  const std::string encoding_text = vm["encoding"].as<std::string>();
  const auto encoding = parse_cost_encoding(encoding_text);
  if (!encoding) throw InputError("--encoding: expected log8, float16 or float32, got '" + encoding_text + "'");
  check_out_file("--out", out, vm.count("force") != 0, {in});

  const CostEncoding from = read_trace_summary(in).encoding;
  Trace trace = read_trace(in);
  const auto bytes_in = static_cast<std::int64_t>(std::filesystem::file_size(in));
  std::string note = std::string(to_string(from)) + " trace " + in + " (" + std::to_string(bytes_in) + " bytes), " +
                     utc_now() + ": " + command_line("trace-encode", argc, argv);
  if (!trace.header.encoded_from.empty()) note += "; that one encoded from " + trace.header.encoded_from;
  trace.header.encoded_from = note;
  std::vector<float> decoded;
  write_out_file("--out", out, vm.count("force") != 0, [&](const std::string& file) {
    write_trace(file, trace, *encoding);
    decoded = read_trace(file).cost_ms;  // the loss as a reader sees it, checked before the file becomes OUT
    if (decoded.size() != trace.cost_ms.size()) throw std::logic_error(file + ": the cost count changed");
  });
  const EncodingLoss loss = encoding_loss(trace.cost_ms, decoded, out);
  const auto bytes_out = static_cast<std::int64_t>(std::filesystem::file_size(out));
  const Log8Range range = log8_range(trace.cost_ms);
  const double bound = std::expm1(range.step / 2);
  const double hi_ms = log8_decode(255, range);  // the largest cost, exactly

  std::fprintf(stderr, "brickyard trace-encode: %s (%s, %lld bytes) -> %s (%s, %lld bytes): %d frames x %zu boxes\n",
               in.c_str(), to_string(from), static_cast<long long>(bytes_in), out.c_str(), to_string(*encoding),
               static_cast<long long>(bytes_out), trace.frames, trace.boxes.size());
  if (*encoding == CostEncoding::log8) {
    std::fprintf(stderr, "  log8 range %.6g .. %.6g ms, step %.6g: relative rounding <= exp(step/2) - 1 = %s\n",
                 range.lo_ms, hi_ms, range.step, percent(bound).c_str());
  }
  std::fprintf(stderr,
               "  relative error per cost |decoded/original - 1|: max %s, median %s, mean %s (%zu costs, %zu "
               "of them 0 and kept 0)\n",
               percent(loss.max).c_str(), percent(loss.median).c_str(), percent(loss.mean).c_str(), loss.costs,
               loss.zeros);
  if (vm.count("json") != 0) {
    Json doc{{"in", in},
             {"out", out},
             {"from", to_string(from)},
             {"encoding", to_string(*encoding)},
             {"frames", trace.frames},
             {"boxes", trace.boxes.size()},
             {"bytes_in", bytes_in},
             {"bytes_out", bytes_out},
             {"costs", loss.costs},
             {"zeros", loss.zeros},
             {"relative_error", {{"max", loss.max}, {"median", loss.median}, {"mean", loss.mean}}}};
    if (*encoding == CostEncoding::log8) {
      doc["log8"] = Json{{"lo_ms", range.lo_ms}, {"hi_ms", hi_ms}, {"step", range.step}, {"bound", bound}};
    }
    print_json(doc);
  }
  return 0;
}

}  // namespace brickyard
