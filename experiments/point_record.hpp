#pragma once
// A finished point's results as one JSON value and back, bit for bit (as CBOR, every double keeps its bits): what the
// resume log (experiments/resume_log.hpp) stores and what MPI ranks send to rank 0. Everything the result files use
// is in it.
#include <cstddef>

#include "experiments/json_input.hpp"
#include "experiments/runner.hpp"

namespace brickyard {

// Every camera seed's run of the point (PointResult::per_seed, or its result alone).
Json point_record_json(std::size_t index, const PointResult& point);
// A point of one run.
Json point_record_json(std::size_t index, const RunResult& run);

// The point's index, and its results (finished: its runs and their aggregate over the seeds) in `out`. Throws
// nlohmann's exceptions for a value that point_record_json did not write.
std::size_t point_record_from(const Json& record, PointResult& out);

}  // namespace brickyard
