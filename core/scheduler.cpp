#include "core/scheduler.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace brickyard {

namespace {

// Improvements smaller than this (relative) are ignored, so rounding can never make a search cycle or chase ulps.
constexpr double relative_margin = 1e-12;
// The subset bound (4) enumerates holder sets as 64-bit masks and compares every pair of them.
constexpr int max_subset_devices = 64;
constexpr std::size_t max_subset_sets = 256;

std::string job_name(const JobSet& jobs, std::size_t j) {
  std::string name = "job " + std::to_string(j);
  if (j < jobs.brick.size() && jobs.brick[j].value() >= 0)
    name += " (brick " + std::to_string(jobs.brick[j].value()) + ")";
  return name;
}

// Shortest round-trip form: std::to_string would print 1e-12 as 0.000000.
std::string number(double v) {
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return {buf.data(), result.ptr};
}

// Validates and fills ws.speed.
void validate_into(const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws) {
  const int devices = problem.devices;
  if (devices < 1) throw std::invalid_argument("devices: expected >= 1, got " + std::to_string(devices));
  const auto d_count = static_cast<std::size_t>(devices);
  if (!problem.speeds.empty() && problem.speeds.size() != d_count) {
    throw std::invalid_argument("speeds: expected " + std::to_string(devices) + " values (one per device), got " +
                                std::to_string(problem.speeds.size()));
  }
  ws.speed.assign(d_count, 1.0);
  for (std::size_t d = 0; d < problem.speeds.size(); ++d) {
    const double s = problem.speeds[d];
    if (!std::isfinite(s) || s <= 0) {
      throw std::invalid_argument("speeds[" + std::to_string(d) + "]: expected a finite speed > 0, got " + number(s));
    }
    ws.speed[d] = s;
  }
  if (problem.upload_cost && (!std::isfinite(*problem.upload_cost) || *problem.upload_cost < 0)) {
    throw std::invalid_argument("upload cost: expected finite >= 0, got " + number(*problem.upload_cost));
  }
  const std::size_t n = jobs.size();
  if (jobs.offset.size() != n + 1 || jobs.offset.front() != 0 ||
      jobs.offset.back() != static_cast<std::int32_t>(jobs.holders.size())) {
    throw std::invalid_argument("jobs: offsets do not describe " + std::to_string(n) + " jobs over " +
                                std::to_string(jobs.holders.size()) + " holders");
  }
  if (!jobs.brick.empty() && jobs.brick.size() != n) {
    throw std::invalid_argument("jobs: expected no brick ids or " + std::to_string(n) + ", got " +
                                std::to_string(jobs.brick.size()));
  }
  ws.stamp.assign(d_count, -1);
  for (std::size_t j = 0; j < n; ++j) {
    if (jobs.offset[j + 1] < jobs.offset[j])
      throw std::invalid_argument("jobs: offsets decrease at " + job_name(jobs, j));
    const double c = jobs.cost[j];
    if (!std::isfinite(c) || c < 0) {
      throw std::invalid_argument(job_name(jobs, j) + ": cost: expected finite >= 0, got " + number(c));
    }
    const std::span<const DeviceId> hs = jobs.holders_of(j);
    if (hs.empty() && !problem.upload_cost) {
      throw std::invalid_argument(job_name(jobs, j) + ": no device holds its brick and upload is not allowed");
    }
    for (const DeviceId h : hs) {
      if (h.value() < 0 || h.value() >= devices) {
        throw std::invalid_argument(job_name(jobs, j) + ": holder " + std::to_string(h.value()) + " out of range [0, " +
                                    std::to_string(devices) + ")");
      }
      if (ws.stamp[h.index()] == static_cast<std::int32_t>(j)) {
        throw std::invalid_argument(job_name(jobs, j) + ": holder " + std::to_string(h.value()) + " listed twice");
      }
      ws.stamp[h.index()] = static_cast<std::int32_t>(j);
    }
  }
}

// Read-only view of a validated problem: the time a job takes on a device.
struct Instance {
  const JobSet& jobs;
  const std::vector<double>& speed;
  double upload;  // C; only used for jobs without holders, which validation allows only when upload is on
  int devices;

  [[nodiscard]] bool is_upload(std::size_t j) const { return jobs.offset[j + 1] == jobs.offset[j]; }
  [[nodiscard]] double time(std::size_t j, std::size_t d) const {
    const double t = jobs.cost[j] / speed[d];
    return is_upload(j) ? t + upload : t;
  }
};

Instance instance_of(const ScheduleProblem& problem, const JobSet& jobs, const ScheduleWorkspace& ws) {
  return {jobs, ws.speed, problem.upload_cost.value_or(0.0), problem.devices};
}

double max_of(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

// Loads of an assignment, each device's jobs summed in greedy order: the one order every scheduler reports, so equal
// assignments give equal loads and the greedy's running loads are already these.
void canonical_loads(const Instance& in, const ScheduleWorkspace& ws, std::span<const std::int32_t> device_of,
                     std::vector<double>& load) {
  load.assign(static_cast<std::size_t>(in.devices), 0.0);
  for (const auto& [cost, j] : ws.sorted) {
    const auto d = static_cast<std::size_t>(device_of[static_cast<std::size_t>(j)]);
    load[d] += in.time(static_cast<std::size_t>(j), d);
  }
}

double lower_bound_core(const Instance& in, ScheduleWorkspace& ws) {
  const std::size_t n = in.jobs.size();
  const auto d_count = static_cast<std::size_t>(in.devices);
  double max_speed = ws.speed[0], min_speed = ws.speed[0], total_speed = 0;
  for (const double s : ws.speed) {
    max_speed = std::max(max_speed, s);
    min_speed = std::min(min_speed, s);
    total_speed += s;
  }
  std::vector<double>& single = ws.scratch_load;  // work only device d can do
  single.assign(d_count, 0.0);
  double bound = 0, work = 0, compensation = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double c = in.jobs.cost[j];
    const std::span<const DeviceId> hs = in.jobs.holders_of(j);
    double fastest = 0, w = c;
    if (hs.empty()) {
      fastest = c / max_speed + in.upload;
      w = c + in.upload * min_speed;
    } else {
      // Correctly rounded division is monotone, so c / (the largest speed) is the least of the c / speed_h.
      double speed = ws.speed[hs[0].index()];
      for (const DeviceId h : hs.subspan(1)) speed = std::max(speed, ws.speed[h.index()]);
      fastest = c / speed;
      if (hs.size() == 1) single[hs[0].index()] += c;
    }
    bound = std::max(bound, fastest);
    const double t = work + w;  // Neumaier: the sum may run over 10^5 jobs
    compensation += std::abs(work) >= w ? (work - t) + w : (w - t) + work;
    work = t;
  }
  bound = std::max(bound, (work + compensation) / total_speed);
  for (std::size_t d = 0; d < d_count; ++d) bound = std::max(bound, single[d] / ws.speed[d]);

  if (in.devices > max_subset_devices) return bound;
  ws.mask_work.clear();
  // Counts the distinct sets on the way (open addressing, 0 = free: no job's mask is 0), so that a frame with more
  // than max_subset_sets of them gives up before sorting its jobs.
  std::array<std::uint64_t, 2 * max_subset_sets> seen{};
  std::size_t distinct = 0;
  for (std::size_t j = 0; j < n; ++j) {
    std::uint64_t mask = 0;
    for (const DeviceId h : in.jobs.holders_of(j)) mask |= std::uint64_t{1} << h.value();
    if (mask == 0) continue;
    ws.mask_work.emplace_back(mask, in.jobs.cost[j]);
    std::size_t slot = static_cast<std::size_t>((mask * 0x9E37'79B9'7F4A'7C15ULL) >> 32) % seen.size();
    while (seen[slot] != 0 && seen[slot] != mask) slot = (slot + 1) % seen.size();
    if (seen[slot] == 0) {
      if (++distinct > max_subset_sets) return bound;
      seen[slot] = mask;
    }
  }
  std::sort(ws.mask_work.begin(), ws.mask_work.end());
  std::size_t sets = 0;
  for (std::size_t i = 0; i < ws.mask_work.size(); ++i) {
    if (sets > 0 && ws.mask_work[sets - 1].first == ws.mask_work[i].first) {
      ws.mask_work[sets - 1].second += ws.mask_work[i].second;
    } else {
      ws.mask_work[sets++] = ws.mask_work[i];
    }
  }
  if (sets > max_subset_sets) return bound;
  for (std::size_t s = 0; s < sets; ++s) {
    const std::uint64_t set = ws.mask_work[s].first;
    double speed = 0;
    for (std::uint64_t bits = set; bits != 0; bits &= bits - 1)
      speed += ws.speed[static_cast<std::size_t>(std::countr_zero(bits))];
    double inside = 0;
    for (std::size_t t = 0; t < sets; ++t) {
      if ((ws.mask_work[t].first & ~set) == 0) inside += ws.mask_work[t].second;
    }
    bound = std::max(bound, inside / speed);
  }
  return bound;
}

// The paper's greedy into out.device_of_job / out.load / out.makespan / out.uploads; fills ws.sorted.
void greedy_core(const Instance& in, ScheduleWorkspace& ws, Schedule& out) {
  const std::size_t n = in.jobs.size();
  const auto d_count = static_cast<std::size_t>(in.devices);
  ws.sorted.resize(n);
  for (std::size_t j = 0; j < n; ++j) ws.sorted[j] = {in.jobs.cost[j], static_cast<std::int32_t>(j)};
  // Cost descending, ties by job index: a total order, so the result is what a stable sort gives. Callers usually
  // pass the jobs in that order already (the simulator does), and checking costs one pass.
  const auto before = [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  };
  if (!std::is_sorted(ws.sorted.begin(), ws.sorted.end(), before)) {
    std::sort(ws.sorted.begin(), ws.sorted.end(), before);
  }
  out.device_of_job.assign(n, DeviceId(0));
  out.load.assign(d_count, 0.0);
  out.uploads = 0;
  for (const auto& [cost, job] : ws.sorted) {
    const auto j = static_cast<std::size_t>(job);
    const std::span<const DeviceId> hs = in.jobs.holders_of(j);
    std::size_t best = 0;
    double best_load = 0;
    if (hs.empty()) {
      ++out.uploads;
      best_load = out.load[0] + in.time(j, 0);
      for (std::size_t d = 1; d < d_count; ++d) {
        const double l = out.load[d] + in.time(j, d);
        if (l < best_load) best_load = l, best = d;
      }
    } else {
      best = hs[0].index();
      best_load = out.load[best] + cost / ws.speed[best];
      for (const DeviceId h : hs.subspan(1)) {
        const std::size_t d = h.index();
        const double l = out.load[d] + cost / ws.speed[d];
        if (l < best_load || (l == best_load && d < best)) best_load = l, best = d;
      }
    }
    out.load[best] = best_load;
    out.device_of_job[j] = DeviceId(static_cast<std::int32_t>(best));
  }
  out.makespan = max_of(out.load);
}

void improve_core(const Instance& in, ScheduleWorkspace& ws, Schedule& out, std::size_t max_steps) {
  const std::size_t n = in.jobs.size();
  const auto d_count = static_cast<std::size_t>(in.devices);
  if (d_count < 2 || n < 2) return;
  std::vector<std::int32_t>& device_of = ws.scratch_device;
  std::vector<double>& load = ws.scratch_load;
  device_of.resize(n);
  for (std::size_t j = 0; j < n; ++j) device_of[j] = out.device_of_job[j].value();
  load = out.load;
  ws.jobs_on.resize(d_count);
  for (auto& list : ws.jobs_on) list.clear();
  ws.position.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    auto& list = ws.jobs_on[static_cast<std::size_t>(device_of[j])];
    ws.position[j] = static_cast<std::int32_t>(list.size());
    list.push_back(static_cast<std::int32_t>(j));
  }
  const auto remove = [&](std::int32_t job) {
    auto& list = ws.jobs_on[static_cast<std::size_t>(device_of[static_cast<std::size_t>(job)])];
    const auto at = static_cast<std::size_t>(ws.position[static_cast<std::size_t>(job)]);
    list[at] = list.back();
    ws.position[static_cast<std::size_t>(list[at])] = static_cast<std::int32_t>(at);
    list.pop_back();
  };
  const auto place = [&](std::int32_t job, std::size_t d) {
    auto& list = ws.jobs_on[d];
    ws.position[static_cast<std::size_t>(job)] = static_cast<std::int32_t>(list.size());
    list.push_back(job);
    device_of[static_cast<std::size_t>(job)] = static_cast<std::int32_t>(d);
  };

  // A step moves job j from m to e and, optionally (k >= 0), a job k from e on to f (f == m: a swap); load_* are the
  // loads of the devices it touches after it.
  struct Step {
    std::int32_t j{-1}, k{-1};
    std::size_t e{0}, f{0};
    double load_m{0}, load_e{0}, load_f{0};
  };
  const auto options = [&](std::size_t job) {
    const std::span<const DeviceId> hs = in.jobs.holders_of(job);
    return hs.empty() ? d_count : hs.size();
  };
  const auto option = [&](std::size_t job, std::size_t o) {
    const std::span<const DeviceId> hs = in.jobs.holders_of(job);
    return hs.empty() ? o : hs[o].index();
  };
  bool changed = false;
  for (std::size_t step = 0; step < max_steps; ++step) {
    const auto m = static_cast<std::size_t>(std::max_element(load.begin(), load.end()) - load.begin());
    const double lm = load[m];
    double best_peak = lm - lm * relative_margin;
    Step best;
    // Plain moves first: they are cheap, and the peak they reach prunes most chains below.
    for (const std::int32_t job : ws.jobs_on[m]) {
      const auto j = static_cast<std::size_t>(job);
      const double tjm = in.time(j, m);
      for (std::size_t o = 0; o < options(j); ++o) {
        const std::size_t e = option(j, o);
        if (e == m) continue;
        const double tje = in.time(j, e);
        const double peak = std::max(lm - tjm, load[e] + tje);
        if (peak < best_peak) best_peak = peak, best = {job, -1, e, 0, lm - tjm, load[e] + tje, 0};
      }
    }
    for (const std::int32_t job : ws.jobs_on[m]) {
      const auto j = static_cast<std::size_t>(job);
      const double tjm = in.time(j, m);
      if (lm - tjm >= best_peak) continue;  // every step moving j leaves m at lm - tjm or more
      for (std::size_t o = 0; o < options(j); ++o) {
        const std::size_t e = option(j, o);
        if (e == m) continue;
        const double tje = in.time(j, e);
        for (const std::int32_t other : ws.jobs_on[e]) {
          const auto k = static_cast<std::size_t>(other);
          const double le2 = load[e] - in.time(k, e) + tje;
          if (le2 >= best_peak) continue;  // e's new load, wherever k goes
          for (std::size_t q = 0; q < options(k); ++q) {
            const std::size_t f = option(k, q);
            if (f == e) continue;
            const double tkf = in.time(k, f);
            const double lm2 = f == m ? lm - tjm + tkf : lm - tjm;
            const double lf2 = f == m ? lm2 : load[f] + tkf;
            const double chain_peak = std::max({lm2, le2, lf2});
            if (chain_peak < best_peak) best_peak = chain_peak, best = {job, other, e, f, lm2, le2, lf2};
          }
        }
      }
    }
    if (best.j < 0) break;
    changed = true;
    load[m] = best.load_m;
    load[best.e] = best.load_e;
    if (best.k >= 0) {
      load[best.f] = best.load_f;  // for a swap (f == m) this is load_m again
      remove(best.k);
      place(best.k, best.f);
    }
    remove(best.j);
    place(best.j, best.e);
  }
  if (!changed) return;
  // The steps tracked loads incrementally; judge the result by its canonical loads and keep greedy's schedule unless
  // the new one is really better (rounding must not make improved report more than greedy).
  canonical_loads(in, ws, device_of, load);
  const double makespan = max_of(load);
  if (makespan < out.makespan) {
    for (std::size_t j = 0; j < n; ++j) out.device_of_job[j] = DeviceId(device_of[j]);
    out.load = load;
    out.makespan = makespan;
  }
}

// Depth-first branch and bound over the jobs in greedy order; ws.scratch_load holds the loads of the partial
// assignment (summed in greedy order, hence canonical at the leaves).
//
// Node bound: jobs whose holders all lie in a device set S can only run on S, so any completion has makespan
// T ≥ (Σ_{d∈S} load_d · speed_d + unplaced work confined to S) / Σ_{d∈S} speed_d. S ranges over the distinct holder
// sets (as masks, when the subset bound of schedule_lower_bound() does) and the set of all devices.
class ExactSearch {
 public:
  ExactSearch(const Instance& in, ScheduleWorkspace& ws, Schedule& out) : in_(in), ws_(ws), out_(out) {}

  void run() {
    const std::size_t n = in_.jobs.size();
    const auto d_count = static_cast<std::size_t>(in_.devices);
    if (n == 0 || out_.makespan <= out_.lower_bound * (1 + relative_margin)) return;
    build_sets();
    classify_devices();
    ws_.candidates.resize(n * d_count);
    ws_.scratch_device.assign(n, 0);  // by depth: the device of the job at that depth
    ws_.scratch_load.assign(d_count, 0.0);
    ws_.set_load.assign((n + 1) * ws_.sets.size(), 0.0);
    best_ = out_.makespan;
    search(0);
    if (!found_) return;
    for (std::size_t k = 0; k < n; ++k) {
      out_.device_of_job[static_cast<std::size_t>(ws_.sorted[k].second)] = DeviceId(best_assignment_[k]);
    }
    std::vector<std::int32_t>& device_of = ws_.scratch_device;
    for (std::size_t j = 0; j < n; ++j) device_of[j] = out_.device_of_job[j].value();
    canonical_loads(in_, ws_, device_of, out_.load);
    out_.makespan = max_of(out_.load);
  }

 private:
  // The least the job at depth k adds to Σ load × speed on a device of this speed (its cost; plus C × speed for an
  // upload).
  [[nodiscard]] double work(std::size_t k, double speed) const {
    const auto j = static_cast<std::size_t>(ws_.sorted[k].second);
    return in_.is_upload(j) ? in_.jobs.cost[j] + in_.upload * speed : in_.jobs.cost[j];
  }

  [[nodiscard]] std::uint64_t mask_of(std::size_t j) const {
    std::uint64_t mask = 0;
    for (const DeviceId h : in_.jobs.holders_of(j)) mask |= std::uint64_t{1} << h.value();
    return mask;
  }

  [[nodiscard]] bool contains(std::size_t set, std::size_t d) const {
    return !use_masks_ || ((ws_.sets[set] >> d) & 1U) != 0;
  }

  void build_sets() {
    const std::size_t n = in_.jobs.size();
    const auto d_count = static_cast<std::size_t>(in_.devices);
    use_masks_ = in_.devices <= max_subset_devices;
    const std::uint64_t all = d_count >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << d_count) - 1;
    ws_.sets.clear();
    if (use_masks_) {
      for (std::size_t j = 0; j < n; ++j) {
        if (!in_.is_upload(j)) ws_.sets.push_back(mask_of(j));
      }
      std::sort(ws_.sets.begin(), ws_.sets.end());
      ws_.sets.erase(std::unique(ws_.sets.begin(), ws_.sets.end()), ws_.sets.end());
      if (ws_.sets.size() > max_subset_sets) ws_.sets.clear();
      if (ws_.sets.empty() || ws_.sets.back() != all) ws_.sets.push_back(all);  // the largest mask sorts last
    } else {
      ws_.sets.push_back(all);  // stands for every device: contains() is always true
    }
    const std::size_t m = ws_.sets.size();
    ws_.set_speed.assign(m, 0.0);
    for (std::size_t s = 0; s < m; ++s) {
      for (std::size_t d = 0; d < d_count; ++d) {
        if (contains(s, d)) ws_.set_speed[s] += ws_.speed[d];
      }
    }
    const double min_speed = *std::min_element(ws_.speed.begin(), ws_.speed.end());
    ws_.confined.assign((n + 1) * m, 0.0);
    for (std::size_t k = n; k-- > 0;) {
      const auto j = static_cast<std::size_t>(ws_.sorted[k].second);
      const std::uint64_t mask = in_.is_upload(j) ? all : mask_of(j);
      const double w = work(k, min_speed);
      for (std::size_t s = 0; s < m; ++s) {
        const bool confined = !use_masks_ || (mask & ~ws_.sets[s]) == 0;
        ws_.confined[k * m + s] = ws_.confined[(k + 1) * m + s] + (confined ? w : 0.0);
      }
    }
  }

  // Devices with the same speed that hold the same jobs are interchangeable: with equal loads, trying one of them
  // covers the others.
  void classify_devices() {
    const std::size_t n = in_.jobs.size();
    const auto d_count = static_cast<std::size_t>(in_.devices);
    const std::size_t words = (n + 63) / 64;
    ws_.signature.assign(d_count * words, 0);
    for (std::size_t j = 0; j < n; ++j) {
      for (const DeviceId h : in_.jobs.holders_of(j))
        ws_.signature[h.index() * words + j / 64] |= std::uint64_t{1} << (j % 64);
    }
    ws_.device_class.assign(d_count, -1);
    for (std::size_t d = 0; d < d_count; ++d) {
      ws_.device_class[d] = static_cast<std::int32_t>(d);
      for (std::size_t e = 0; e < d; ++e) {
        if (ws_.device_class[e] != static_cast<std::int32_t>(e) || ws_.speed[e] != ws_.speed[d]) continue;
        if (std::equal(ws_.signature.begin() + static_cast<std::ptrdiff_t>(e * words),
                       ws_.signature.begin() + static_cast<std::ptrdiff_t>((e + 1) * words),
                       ws_.signature.begin() + static_cast<std::ptrdiff_t>(d * words))) {
          ws_.device_class[d] = static_cast<std::int32_t>(e);
          break;
        }
      }
    }
  }

  [[nodiscard]] double threshold() const { return best_ - best_ * relative_margin; }

  void search(std::size_t k) {
    const std::size_t n = in_.jobs.size();
    std::vector<double>& load = ws_.scratch_load;
    if (k == n) {
      best_ = max_of(load);
      best_assignment_.assign(ws_.scratch_device.begin(), ws_.scratch_device.end());
      found_ = true;
      done_ = best_ <= out_.lower_bound * (1 + relative_margin);
      return;
    }
    const auto j = static_cast<std::size_t>(ws_.sorted[k].second);
    const std::span<const DeviceId> hs = in_.jobs.holders_of(j);
    const auto d_count = static_cast<std::size_t>(in_.devices);
    const std::size_t options = hs.empty() ? d_count : hs.size();
    auto* const cand = ws_.candidates.data() + k * d_count;
    std::size_t count = 0;
    for (std::size_t o = 0; o < options; ++o) {
      const std::size_t d = hs.empty() ? o : hs[o].index();
      const double l = load[d] + in_.time(j, d);
      if (l < threshold()) cand[count++] = {l, static_cast<std::int32_t>(d)};
    }
    std::sort(cand, cand + count);  // least loaded first: good schedules early, so the bound bites
    const std::size_t m = ws_.sets.size();
    const double* const here = ws_.set_load.data() + k * m;
    double* const next = ws_.set_load.data() + (k + 1) * m;
    const double* const unplaced = ws_.confined.data() + (k + 1) * m;
    for (std::size_t i = 0; i < count; ++i) {
      const auto [l, dev] = cand[i];
      const auto d = static_cast<std::size_t>(dev);
      if (l >= threshold()) break;  // sorted by l, and the threshold only falls
      bool symmetric = false;
      for (std::size_t p = 0; p < i && !symmetric; ++p) {
        const auto e = static_cast<std::size_t>(cand[p].second);
        symmetric = ws_.device_class[e] == ws_.device_class[d] && load[e] == load[d];
      }
      if (symmetric) continue;
      const double w = work(k, ws_.speed[d]);
      double bound = 0;
      for (std::size_t s = 0; s < m; ++s) {
        next[s] = contains(s, d) ? here[s] + w : here[s];
        bound = std::max(bound, (next[s] + unplaced[s]) / ws_.set_speed[s]);
      }
      if (bound >= threshold()) continue;
      const double old = load[d];
      load[d] = l;
      ws_.scratch_device[k] = dev;
      search(k + 1);
      load[d] = old;
      if (done_) return;
    }
  }

  const Instance& in_;
  ScheduleWorkspace& ws_;
  Schedule& out_;
  bool use_masks_{false};
  double best_{0};
  std::vector<std::int32_t> best_assignment_;  // by depth
  bool found_{false}, done_{false};
};

}  // namespace

void JobSet::add(double c, std::span<const DeviceId> job_holders, BrickId b) {
  cost.push_back(c);
  holders.insert(holders.end(), job_holders.begin(), job_holders.end());
  offset.push_back(static_cast<std::int32_t>(holders.size()));
  brick.push_back(b);
}

void JobSet::clear() {
  cost.clear();
  offset.assign(1, 0);
  holders.clear();
  brick.clear();
}

SchedulerKind parse_scheduler_kind(std::string_view name) {
  if (name == "greedy") return SchedulerKind::greedy;
  if (name == "improved") return SchedulerKind::improved;
  if (name == "exact") return SchedulerKind::exact;
  throw std::invalid_argument("scheduler: expected greedy, improved or exact, got '" + std::string(name) + "'");
}

std::string_view to_string(SchedulerKind k) {
  switch (k) {
    case SchedulerKind::greedy:
      return "greedy";
    case SchedulerKind::improved:
      return "improved";
    case SchedulerKind::exact:
      return "exact";
  }
  throw std::invalid_argument("scheduler kind: unknown value " + std::to_string(static_cast<int>(k)));
}

void validate(const ScheduleProblem& problem, const JobSet& jobs) {
  ScheduleWorkspace ws;
  validate_into(problem, jobs, ws);
}

double schedule_lower_bound(const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws) {
  validate_into(problem, jobs, ws);
  return lower_bound_core(instance_of(problem, jobs, ws), ws);
}

double schedule_lower_bound(const ScheduleProblem& problem, const JobSet& jobs) {
  ScheduleWorkspace ws;
  return schedule_lower_bound(problem, jobs, ws);
}

void schedule_greedy(const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws, Schedule& out) {
  validate_into(problem, jobs, ws);
  const Instance in = instance_of(problem, jobs, ws);
  out.lower_bound = lower_bound_core(in, ws);
  greedy_core(in, ws, out);
}

Schedule schedule_greedy(const ScheduleProblem& problem, const JobSet& jobs) {
  ScheduleWorkspace ws;
  Schedule out;
  schedule_greedy(problem, jobs, ws, out);
  return out;
}

void schedule_improved(const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws, Schedule& out,
                       std::size_t max_steps) {
  schedule_greedy(problem, jobs, ws, out);
  improve_core(instance_of(problem, jobs, ws), ws, out, max_steps);
}

Schedule schedule_improved(const ScheduleProblem& problem, const JobSet& jobs, std::size_t max_steps) {
  ScheduleWorkspace ws;
  Schedule out;
  schedule_improved(problem, jobs, ws, out, max_steps);
  return out;
}

void schedule_exact(const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws, Schedule& out,
                    std::size_t max_jobs) {
  if (jobs.size() > max_jobs) {
    throw std::invalid_argument("exact scheduler: expected at most " + std::to_string(max_jobs) + " jobs, got " +
                                std::to_string(jobs.size()));
  }
  schedule_improved(problem, jobs, ws, out);
  ExactSearch(instance_of(problem, jobs, ws), ws, out).run();
}

Schedule schedule_exact(const ScheduleProblem& problem, const JobSet& jobs, std::size_t max_jobs) {
  ScheduleWorkspace ws;
  Schedule out;
  schedule_exact(problem, jobs, ws, out, max_jobs);
  return out;
}

void schedule(SchedulerKind kind, const ScheduleProblem& problem, const JobSet& jobs, ScheduleWorkspace& ws,
              Schedule& out) {
  switch (kind) {
    case SchedulerKind::greedy:
      return schedule_greedy(problem, jobs, ws, out);
    case SchedulerKind::improved:
      return schedule_improved(problem, jobs, ws, out);
    case SchedulerKind::exact:
      return schedule_exact(problem, jobs, ws, out);
  }
  throw std::invalid_argument("scheduler kind: unknown value " + std::to_string(static_cast<int>(kind)));
}

Schedule schedule(SchedulerKind kind, const ScheduleProblem& problem, const JobSet& jobs) {
  ScheduleWorkspace ws;
  Schedule out;
  schedule(kind, problem, jobs, ws, out);
  return out;
}

}  // namespace brickyard
