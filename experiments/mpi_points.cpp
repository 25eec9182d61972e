#include "experiments/mpi_points.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

#if BRICKYARD_HAVE_MPI
#include <mpi.h>

#include <climits>
#include <cstdint>

#include "experiments/json_input.hpp"
#endif

namespace brickyard {

bool launched_as_mpi_rank() {
#if BRICKYARD_HAVE_MPI
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* value = std::getenv(name); value != nullptr && std::atoi(value) > 1) return true;
  }
#endif
  return false;
}

#if BRICKYARD_HAVE_MPI

namespace {

constexpr int kTagSize = 1;
constexpr int kTagData = 2;

Json frames_json(const std::vector<FrameRecord>& frames) {
  Json list = Json::array();
  for (const FrameRecord& f : frames) {
    list.push_back({f.frame, f.max_render_ms, f.min_render_ms, f.frame_ms, f.jobs, f.splits, f.merges, f.bytes_moved,
                    f.events, f.lower_bound_ms, f.device_render_ms});
  }
  return list;
}

std::vector<FrameRecord> frames_from(const Json& list) {
  std::vector<FrameRecord> frames;
  frames.reserve(list.size());
  for (const Json& f : list) {
    FrameRecord r;
    r.frame = f[0].get<std::int32_t>();
    r.max_render_ms = f[1].get<double>();
    r.min_render_ms = f[2].get<double>();
    r.frame_ms = f[3].get<double>();
    r.jobs = f[4].get<std::int32_t>();
    r.splits = f[5].get<std::int32_t>();
    r.merges = f[6].get<std::int32_t>();
    r.bytes_moved = f[7].get<std::int64_t>();
    r.events = f[8].get<std::int64_t>();
    r.lower_bound_ms = f[9].get<double>();
    r.device_render_ms = f[10].get<std::vector<double>>();
    frames.push_back(std::move(r));
  }
  return frames;
}

Json run_json(const RunResult& r) {
  const RunMetrics& m = r.metrics;
  return {{"metrics",
           {m.mean_max_render_ms, m.mean_min_render_ms, m.mean_frame_ms, m.redundancy, m.jobs_per_frame, m.frames,
            m.events, m.sim_wall_s}},
          {"listing2",
           {r.listing2.rounds, r.listing2.swaps, r.listing2.pairs_searched, r.listing2.work, r.listing2.converged,
            r.listing2.table_too_large}},
          {"effects", r.effects},
          {"reproducible", r.reproducible},
          {"frames", frames_json(r.frames)}};
}

RunResult run_from(const Json& item) {
  RunResult r;
  RunMetrics& m = r.metrics;
  const Json& v = item["metrics"];
  m.mean_max_render_ms = v[0].get<double>();
  m.mean_min_render_ms = v[1].get<double>();
  m.mean_frame_ms = v[2].get<double>();
  m.redundancy = v[3].get<double>();
  m.jobs_per_frame = v[4].get<double>();
  m.frames = v[5].get<std::int64_t>();
  m.events = v[6].get<std::int64_t>();
  m.sim_wall_s = v[7].get<double>();
  const Json& l = item["listing2"];
  OptimizeStats& stats = r.listing2;
  stats.rounds = l[0].get<int>();
  stats.swaps = l[1].get<std::int64_t>();
  stats.pairs_searched = l[2].get<std::int64_t>();
  stats.work = l[3].get<std::int64_t>();
  stats.converged = l[4].get<bool>();
  stats.table_too_large = l[5].get<bool>();
  r.effects = item["effects"].get<std::vector<std::string>>();
  r.reproducible = item["reproducible"].get<bool>();
  r.frames = frames_from(item["frames"]);
  return r;
}

// One rank's finished points, each as its runs over the camera seeds. CBOR keeps every double bit for bit.
std::vector<std::uint8_t> encode(const std::vector<PointResult>& results, const std::vector<std::size_t>& mine) {
  Json list = Json::array();
  for (const std::size_t i : mine) {
    if (!results[i].finished) continue;
    Json seeds = Json::array();
    for (const RunResult& r : results[i].per_seed) seeds.push_back(run_json(r));
    list.push_back({{"index", i}, {"seeds", std::move(seeds)}});
  }
  return Json::to_cbor(list);
}

void decode(const std::vector<std::uint8_t>& bytes, std::vector<PointResult>& results) {
  for (const Json& item : Json::from_cbor(bytes)) {
    PointResult& p = results.at(item["index"].get<std::size_t>());
    p.per_seed.clear();
    for (const Json& seed : item["seeds"]) p.per_seed.push_back(run_from(seed));
    p.result = aggregate_seeds(p.per_seed);
    p.finished = true;
  }
}

// MPI counts are ints: large messages go in pieces of at most 1 GiB.
constexpr std::size_t kChunk = std::size_t{1} << 30;

void send_bytes(const std::vector<std::uint8_t>& bytes) {
  const std::uint64_t size = bytes.size();
  MPI_Send(&size, 1, MPI_UINT64_T, 0, kTagSize, MPI_COMM_WORLD);
  for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
    const int n = static_cast<int>(std::min(kChunk, bytes.size() - at));
    MPI_Send(bytes.data() + at, n, MPI_BYTE, 0, kTagData, MPI_COMM_WORLD);
  }
}

std::vector<std::uint8_t> receive_bytes(int from) {
  std::uint64_t size = 0;
  MPI_Recv(&size, 1, MPI_UINT64_T, from, kTagSize, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  std::vector<std::uint8_t> bytes(size);
  for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
    const int n = static_cast<int>(std::min(kChunk, bytes.size() - at));
    MPI_Recv(bytes.data() + at, n, MPI_BYTE, from, kTagData, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  return bytes;
}

}  // namespace

MpiSession::MpiSession() {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

void MpiSession::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);  // MPI_Abort does not return; should it, this rank still ends
}

std::vector<PointResult> run_points_mpi(const std::vector<Point>& points, const RunnerOptions& options,
                                        const MpiSession& mpi) {
  const std::vector<std::size_t> mine = points_of_rank(points.size(), mpi.rank(), mpi.size());
  std::vector<PointResult> results = run_points(points, options, &mine);
  if (mpi.rank() != 0) {
    send_bytes(encode(results, mine));
    return results;
  }
  for (int r = 1; r < mpi.size(); ++r) decode(receive_bytes(r), results);
  return results;
}

#else

MpiSession::MpiSession() { throw std::logic_error("brickyard was built without MPI"); }
MpiSession::~MpiSession() = default;
void MpiSession::abort(int code) const { std::_Exit(code); }
std::vector<PointResult> run_points_mpi(const std::vector<Point>& points, const RunnerOptions& options,
                                        const MpiSession&) {
  return run_points(points, options);
}

#endif

}  // namespace brickyard
