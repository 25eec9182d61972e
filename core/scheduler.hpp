#pragma once
// Job scheduling (Sec. 5.2): which holder device renders each job.
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "core/ids.hpp"

namespace brickyard {

// Jobs in compressed rows: job j's holders are holders[offset[j] .. offset[j+1]).
struct JobSet {
  std::vector<double> cost;
  std::vector<std::int32_t> offset{0};
  std::vector<DeviceId> holders;
  std::vector<BrickId> brick;  // empty or one per job (add() always appends; -1 = unknown): names the brick in errors

  void add(double c, std::span<const DeviceId> job_holders, BrickId b = BrickId(-1));
  void clear();  // keeps the capacity, so a JobSet can be refilled every frame without allocating
  [[nodiscard]] std::size_t size() const { return cost.size(); }
  [[nodiscard]] std::span<const DeviceId> holders_of(std::size_t j) const {
    return {holders.data() + offset[j], static_cast<std::size_t>(offset[j + 1] - offset[j])};
  }
};

struct ScheduleProblem {
  int devices{0};
  std::vector<double> speeds;         // empty: all 1; cost of job j on device d = cost_j / speed_d
  std::optional<double> upload_cost;  // allowed: a job no device holds may go anywhere for cost/speed + C
};

struct Schedule {
  std::vector<DeviceId> device_of_job;  // input order
  std::vector<double> load;             // per device
  double makespan{0};
  double lower_bound{0};
  std::int32_t uploads{0};  // jobs placed on a non-holder through upload_cost
};

enum class SchedulerKind { greedy, improved, exact };
// Throws std::invalid_argument naming the value and the accepted names.
SchedulerKind parse_scheduler_kind(std::string_view name);
std::string_view to_string(SchedulerKind k);

// Scratch buffers that the workspace overloads reuse from call to call, so that scheduling every frame allocates
// nothing once the buffers have grown. Their contents mean nothing between calls; a workspace carries no state from
// one call to the next (results never depend on what it was used for before). One per thread.
struct ScheduleWorkspace {
  std::vector<double> speed;                                // per device
  std::vector<std::int32_t> stamp;                          // per device: duplicate-holder check
  std::vector<std::pair<double, std::int32_t>> sorted;      // (cost, job), the greedy order
  std::vector<std::pair<std::uint64_t, double>> mask_work;  // subset bound: holder set → work
  std::vector<std::vector<std::int32_t>> jobs_on;           // local search: jobs per device
  std::vector<std::int32_t> position;                       // local search: a job's place in jobs_on
  std::vector<double> scratch_load;                         // per device
  std::vector<std::int32_t> scratch_device;                 // per job
  std::vector<std::int32_t> device_class;                   // exact: interchangeable devices share a class
  std::vector<std::uint64_t> signature;                     // exact: which jobs each device holds
  std::vector<std::pair<double, std::int32_t>> candidates;  // exact: per depth, (new load, device) to try
  std::vector<std::uint64_t> sets;                          // exact: device sets of the node bound
  std::vector<double> set_speed;                            // exact: total speed per set
  std::vector<double> confined;                             // exact: per depth and set, unplaced work inside it
  std::vector<double> set_load;                             // exact: per depth and set, Σ load × speed
};

// Throws std::invalid_argument for: devices < 1; a speeds list whose length is not the device count, or a speed
// that is not finite and > 0; an upload cost that is not finite and ≥ 0; malformed offsets or a brick list that is
// neither empty nor one per job; and per job (naming the job index and, where known, the brick) a cost that is not
// finite and ≥ 0, a holder out of range, a holder listed twice, or no holder while upload is off.
void validate(const ScheduleProblem& problem, const JobSet& jobs);

// A lower bound on the optimal makespan: the largest of
//  (1) the largest job on its fastest holder (a job without holders: on the fastest device, plus C);
//  (2) work conservation: the total work / the total speed, where a job's work is its cost and an upload job's is
//      cost + C·(slowest speed), the least it can add to the sum over devices of load × speed;
//  (3) per single device d: the work of the jobs that only d holds, / speed_d (any device count);
//  (4) per holder set S that occurs (devices ≤ 64 and at most 256 distinct sets): the work of all jobs whose holders
//      lie inside S, / the total speed of S. Such jobs can only run on S. Upload jobs count only in (1) and (2).
// Valid up to rounding: a tight bound can exceed the optimum by an ulp or so.
double schedule_lower_bound(const ScheduleProblem& problem, const JobSet& jobs);
double schedule_lower_bound(const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws);

// The paper's greedy: jobs by cost descending (stable, ties by id), each to the holder with the smallest load after
// adding it; ties to the lowest device id. Every schedule's loads are summed in this order, so two schedulers that
// place the jobs alike report identical loads.
Schedule schedule_greedy(const ScheduleProblem& problem, const JobSet& jobs);
void schedule_greedy(const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws, Schedule& out);

// Greedy followed by steepest local search. Each step takes the makespan device m (lowest id on ties) and, of all
// moves of one of m's jobs to another of its holders e, optionally followed by moving one of e's jobs on to another
// of its holders f (f = m: a swap), applies the one whose largest new load among the devices it touches is lowest,
// provided that is below m's old load by a relative 1e-12. Each step thus lowers m's load without raising any device
// to it, so the makespan never rises and drops once the devices tied at it are relieved. A step costs
// O(Σ over m's jobs of holders × jobs on that holder × their holders). At most max_steps steps; never worse than
// greedy (the result is judged by its canonical loads).
Schedule schedule_improved(const ScheduleProblem& problem, const JobSet& jobs, std::size_t max_steps = 10000);
void schedule_improved(const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws, Schedule& out,
                       std::size_t max_steps = 10000);

// Branch and bound over the jobs in greedy order, starting from the improved schedule; optimal up to a relative
// 1e-12. Prunes a branch whose makespan so far reaches the best found, or whose work bound does: for the set of all
// devices and (devices ≤ 64, at most 256 distinct sets) every holder set S, (Σ_{d∈S} load·speed + unplaced work
// confined to S) / speed of S. Stops once the best meets the lower bound, and tries only the lowest of
// interchangeable devices (same speed, same jobs held) with equal loads. Exponential in the worst case: 27 paper-like
// jobs on 8 devices take milliseconds on average but up to seconds when costs are less heavy-tailed.
// Throws std::invalid_argument beyond max_jobs jobs.
Schedule schedule_exact(const ScheduleProblem& problem, const JobSet& jobs, std::size_t max_jobs = 40);
void schedule_exact(const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws, Schedule& out,
                    std::size_t max_jobs = 40);

Schedule schedule(SchedulerKind kind, const ScheduleProblem& problem, const JobSet& jobs);
void schedule(SchedulerKind kind, const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws,
              Schedule& out);

}  // namespace brickyard
