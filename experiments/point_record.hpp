#pragma once
// A finished point's results as one JSON value and back, bit for bit (as CBOR, every double keeps its bits): what the
// resume log (experiments/resume_log.hpp) stores and what MPI ranks send to rank 0. Everything the result files use
// is in it; the distribution is not.
#include <cstddef>

#include "experiments/json_input.hpp"
#include "experiments/runner.hpp"

namespace brickyard {

Json point_record_json(std::size_t index, const RunResult& result);

// The point's index, and its results (finished) in `out`. Throws nlohmann's exceptions for a value that
// point_record_json did not write.
std::size_t point_record_from(const Json& record, PointResult& out);

}  // namespace brickyard
