#include "experiments/mpi_points.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

#if BRICKYARD_HAVE_MPI
#include <mpi.h>

#include <climits>
#include <cstdint>

#include "experiments/json_input.hpp"
#include "experiments/point_record.hpp"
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

// One rank's finished points. CBOR keeps every double bit for bit.
std::vector<std::uint8_t> encode(const std::vector<PointResult>& results, const std::vector<std::size_t>& mine) {
  Json list = Json::array();
  for (const std::size_t i : mine) {
    if (results[i].finished) list.push_back(point_record_json(i, results[i]));
  }
  return Json::to_cbor(list);
}

void decode(const std::vector<std::uint8_t>& bytes, std::vector<PointResult>& results) {
  for (const Json& item : Json::from_cbor(bytes)) {
    PointResult p;
    const std::size_t i = point_record_from(item, p);
    results.at(i) = std::move(p);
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

void MpiSession::barrier() const { MPI_Barrier(MPI_COMM_WORLD); }

std::vector<PointResult> run_points_mpi(const std::vector<Point>& points, const RunnerOptions& options,
                                        const MpiSession& mpi, const std::vector<std::size_t>* todo) {
  std::vector<std::size_t> mine =
      points_of_rank(todo != nullptr ? todo->size() : points.size(), mpi.rank(), mpi.size());
  if (todo != nullptr) {
    for (std::size_t& k : mine) k = (*todo)[k];
  }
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
void MpiSession::barrier() const {}
std::vector<PointResult> run_points_mpi(const std::vector<Point>& points, const RunnerOptions& options,
                                        const MpiSession&, const std::vector<std::size_t>* todo) {
  return run_points(points, options, todo);
}

#endif

}  // namespace brickyard
