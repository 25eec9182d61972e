#pragma once
// Sharing an experiment's points among the ranks of an MPI job: static round robin (point i on rank i mod R), every
// rank's results gathered on rank 0, which writes and prints everything. A run that mpirun did not start never
// initialises MPI, and one rank gives the same results as a plain run.
#include <vector>

#include "experiments/config.hpp"
#include "experiments/runner.hpp"

namespace brickyard {

// Whether an MPI launcher started this process as one of several ranks (read from the launcher's environment:
// OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_SIZE > 1). Always false in a build without MPI.
bool launched_as_mpi_rank();

// MPI_Init_thread (funneled: only the main thread calls MPI) for its lifetime, MPI_Finalize after.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  // Ends every rank of the job with `code` (MPI_Abort): for an error on one rank, which the others would wait for
  // forever (in a receive, or in MPI_Finalize).
  [[noreturn]] void abort(int code) const;
  // Returns on every rank once all have called it (MPI_Barrier).
  void barrier() const;

 private:
  int rank_{0};
  int size_{1};
};

// Runs this rank's points and gathers every rank's results on rank 0: there, all points in order (per-frame records
// included when options.keep_frames); elsewhere only this rank's own. Distributions are not gathered (the results
// files do not use them). With `todo`, only those points are shared out (round robin over the list; a resumed run's
// missing points) and the others come back unfinished.
std::vector<PointResult> run_points_mpi(const std::vector<Point>& points, const RunnerOptions& options,
                                        const MpiSession& mpi, const std::vector<std::size_t>* todo = nullptr);

}  // namespace brickyard
