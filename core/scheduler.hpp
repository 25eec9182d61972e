#pragma once
// Job scheduling (Sec. 5.2): which holder device renders each job.
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "core/ids.hpp"

namespace brickyard {

// Jobs in compressed rows: job j's holders are holders[offset[j] .. offset[j+1]).
struct JobSet {
  std::vector<double> cost;
  std::vector<std::int32_t> offset{0};
  std::vector<DeviceId> holders;
  std::vector<BrickId> brick;  // optional (empty or one per job): names the brick in errors

  void add(double c, std::span<const DeviceId> job_holders, BrickId b = BrickId(-1));
  [[nodiscard]] std::size_t size() const { return cost.size(); }
  [[nodiscard]] std::span<const DeviceId> holders_of(std::size_t j) const {
    return {holders.data() + offset[j], static_cast<std::size_t>(offset[j + 1] - offset[j])};
  }
};

struct ScheduleProblem {
  int devices{0};
  std::vector<double> speeds;          // empty: all 1; cost of job j on device d = cost_j / speed_d
  std::optional<double> upload_cost;   // allowed: a job no device holds may go anywhere for cost/speed + C
};

struct Schedule {
  std::vector<DeviceId> device_of_job;  // input order
  std::vector<double> load;             // per device
  double makespan{0};
  double lower_bound{0};
  std::int32_t uploads{0};              // jobs placed on a non-holder through upload_cost
};

enum class SchedulerKind { greedy, improved, exact };
SchedulerKind parse_scheduler_kind(std::string_view name);
std::string_view to_string(SchedulerKind k);

// Throws std::invalid_argument for a job no device holds without upload (naming the job and brick), a negative or
// non-finite cost, a holder out of range, or a non-positive speed.
void validate(const ScheduleProblem& problem, const JobSet& jobs);

// A lower bound on the optimal makespan (max of the largest single job on its fastest holder, and the
// work-conservation bound over devices).
double schedule_lower_bound(const ScheduleProblem& problem, const JobSet& jobs);

// The paper's greedy: jobs by cost descending (stable, ties by id), each to the holder with the smallest load after
// adding it; ties to the lowest device id.
Schedule schedule_greedy(const ScheduleProblem& problem, const JobSet& jobs);
// Greedy followed by local moves and swaps that lower the makespan.
Schedule schedule_improved(const ScheduleProblem& problem, const JobSet& jobs);
// Branch and bound; optimal for small instances. Throws std::invalid_argument beyond max_jobs.
Schedule schedule_exact(const ScheduleProblem& problem, const JobSet& jobs, std::size_t max_jobs = 40);

Schedule schedule(SchedulerKind kind, const ScheduleProblem& problem, const JobSet& jobs);

}  // namespace brickyard
