// brickyard schedule: one scheduling problem from a JSON file, solved by a scheduler of core/.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "core/scheduler.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/json_input.hpp"

namespace brickyard {

namespace {

struct ScheduleInput {
  ScheduleProblem problem;
  JobSet jobs;
};

// JOBS.json: {"devices": D, "jobs": [{"cost": c, "holders": [device ids]}, ...], "speeds": [per device]}. With
// `upload_cost` (--allow-upload C) a job may have no holder.
ScheduleInput read_jobs(const Json& doc, const JsonWhere& where, std::optional<double> upload_cost) {
  const bool upload_allowed = upload_cost.has_value();
  read_object(doc, where);
  check_keys(doc, where, {"devices", "jobs", "speeds"});
  if (!doc.contains("devices")) where.fail_text("an object with \"devices\" and \"jobs\"", "no \"devices\"");
  if (!doc.contains("jobs")) where.fail_text("an object with \"devices\" and \"jobs\"", "no \"jobs\"");
  ScheduleInput in;
  const int devices = static_cast<int>(read_int(doc["devices"], where / "devices", 1, 1 << 20));
  in.problem.devices = devices;
  if (doc.contains("speeds")) {
    const JsonWhere at = where / "speeds";
    const Json& speeds = read_array(doc["speeds"], at);
    if (speeds.size() != static_cast<std::size_t>(devices)) {
      at.fail_text(std::to_string(devices) + " speeds (one per device)", std::to_string(speeds.size()));
    }
    for (std::size_t d = 0; d < speeds.size(); ++d) {
      in.problem.speeds.push_back(read_number(speeds[d], at / d, 0.0, true));
    }
  }
  const JsonWhere jobs_at = where / "jobs";
  const Json& jobs = read_array(doc["jobs"], jobs_at);
  std::vector<DeviceId> holders;
  std::vector<bool> seen(static_cast<std::size_t>(devices));
  double total = 0.0;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const JsonWhere at = jobs_at / j;
    const Json& job = read_object(jobs[j], at);
    check_keys(job, at, {"cost", "holders"});
    if (!job.contains("cost")) at.fail_text("a job with \"cost\" and \"holders\"", "no \"cost\"");
    if (!job.contains("holders")) at.fail_text("a job with \"cost\" and \"holders\"", "no \"holders\"");
    const double cost = read_number(job["cost"], at / "cost", 0.0);
    const JsonWhere holders_at = at / "holders";
    const Json& list = read_array(job["holders"], holders_at);
    if (list.empty() && !upload_allowed) {
      holders_at.fail_text("at least one device holding the job (or --allow-upload C)", "[]");
    }
    holders.clear();
    std::fill(seen.begin(), seen.end(), false);
    for (std::size_t h = 0; h < list.size(); ++h) {
      const auto d = static_cast<int>(read_int(list[h], holders_at / h, 0, devices - 1));
      if (seen[static_cast<std::size_t>(d)]) holders_at.fail_text("distinct device ids", describe(list));
      seen[static_cast<std::size_t>(d)] = true;
      holders.push_back(DeviceId(d));
    }
    in.jobs.add(cost, holders);
    total += cost;
  }
  // Every load is at most the total cost on the slowest device: where that is finite, so are loads and makespan.
  const auto& speeds = in.problem.speeds;
  const double slowest = speeds.empty() ? 1.0 : *std::min_element(speeds.begin(), speeds.end());
  if (!std::isfinite(total / slowest)) {
    jobs_at.fail_text("costs whose sum divided by the smallest speed is a finite number",
                      "a sum that overflows a double");
  }
  // With uploads, C on every job at most.
  if (upload_cost && !std::isfinite(total / slowest + static_cast<double>(in.jobs.size()) * *upload_cost)) {
    throw InputError(
        "--allow-upload: expected a C that keeps every load finite (costs / slowest speed + C per "
        "job), got " +
        number_text(*upload_cost));
  }
  in.problem.upload_cost = upload_cost;
  return in;
}

}  // namespace

int cmd_schedule(int argc, char** argv) {
  po::options_description options("options", 120, 60);
  // One option per line reads better than what the formatter makes of the chain.
  // clang-format off
  options.add_options()
      ("input", po::value<std::string>()->required(), "JOBS.json: {\"devices\":D, \"jobs\":[{\"cost\":c, "
       "\"holders\":[device ids]},...], \"speeds\":[optional, per device]}; costs in ms (loads, makespan and "
       "lower bound come out in ms; a load is the sum of its jobs' costs / the device's speed)")
      ("scheduler", po::value<std::string>()->default_value("greedy"), "greedy | improved | exact")
      ("allow-upload", po::value<double>(), "a job no device holds may go to any device for its cost plus C ms")
      ("json", "print the schedule as one JSON document on stdout");
  // clang-format on
  const CommandSpec spec{"schedule",
                         "--input JOBS.json [--scheduler greedy|improved|exact] [--allow-upload C] [--json]",
                         "Assigns every job to a device (Sec. 5.2) and reports the loads, the makespan and a lower "
                         "bound on the optimal makespan."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, nullptr, argc, argv, vm)) return 0;

  SchedulerKind kind{};
  try {
    kind = parse_scheduler_kind(vm["scheduler"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--scheduler: ") + e.what());
  }
  const std::string path = vm["input"].as<std::string>();
  const std::optional<double> upload =
      vm.count("allow-upload") != 0 ? std::optional(option_number(vm, "allow-upload", 0.0, false)) : std::nullopt;
  ScheduleInput in = read_jobs(read_json_file(path, path), JsonWhere(path), upload);

  Schedule result;
  try {
    validate(in.problem, in.jobs);
    result = schedule(kind, in.problem, in.jobs);
  } catch (const std::invalid_argument& e) {
    throw InputError(path + ": " + e.what());
  }

  if (vm.count("json") != 0) {
    Json doc;
    Json assignment = Json::array();
    for (const DeviceId d : result.device_of_job) assignment.push_back(d.value());
    doc["assignment"] = std::move(assignment);
    doc["loads"] = result.load;
    doc["makespan"] = result.makespan;
    doc["lower_bound"] = result.lower_bound;
    print_json(doc);
    return 0;
  }

  std::cerr << in.jobs.size() << " jobs on " << in.problem.devices << " devices, scheduler " << to_string(kind)
            << "\n\n";
  TextTable jobs({"job", "cost ms", "holders", "device"});
  for (std::size_t j = 0; j < in.jobs.size(); ++j) {
    std::string holders;
    for (const DeviceId d : in.jobs.holders_of(j)) {
      if (!holders.empty()) holders += ',';
      holders += std::to_string(d.value());
    }
    jobs.add_row({std::to_string(j), fixed(in.jobs.cost[j], 3), holders.empty() ? "-" : holders,
                  std::to_string(result.device_of_job[j].value())});
  }
  jobs.print(std::cerr);
  std::cerr << '\n';
  TextTable loads({"device", "speed (relative)", "load ms"});
  for (int d = 0; d < in.problem.devices; ++d) {
    const double speed = in.problem.speeds.empty() ? 1.0 : in.problem.speeds[static_cast<std::size_t>(d)];
    loads.add_row({std::to_string(d), fixed(speed, 3), fixed(result.load[static_cast<std::size_t>(d)], 3)});
  }
  loads.print(std::cerr);
  std::cerr << "\nmakespan " << fixed(result.makespan, 4) << " ms, lower bound " << fixed(result.lower_bound, 4)
            << " ms";
  if (result.lower_bound > 0) std::cerr << " (ratio " << fixed(result.makespan / result.lower_bound, 4) << ")";
  if (result.uploads > 0) std::cerr << ", " << result.uploads << " uploads";
  std::cerr << '\n';
  return 0;
}

}  // namespace brickyard
