#include "experiments/point_record.hpp"

#include "sim/frame_engine.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace brickyard {

namespace {

Json parts_json(const FrameTimeParts& p) {
  return {p.schedule_ms, p.render_ms, p.upload_wait_ms, p.transfer_ms, p.composite_ms, p.broadcast_ms};
}

FrameTimeParts parts_from(const Json& v) {
  return {v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>(),
          v.at(3).get<double>(), v.at(4).get<double>(), v.at(5).get<double>()};
}

Json distribution_ids(const Distribution& dist) {
  Json list = Json::array();
  for (const auto& bricks : dist.bricks_of) {
    Json ids = Json::array();
    for (const BrickId b : bricks) ids.push_back(b.value());
    list.push_back(std::move(ids));
  }
  return list;
}

Json trace_json(const std::vector<EngineTraceEvent>& trace) {
  Json list = Json::array();
  for (const EngineTraceEvent& e : trace) {
    list.push_back({static_cast<int>(e.kind), e.device, e.peer, e.start.ns(), e.end.ns(), e.bytes});
  }
  return list;
}

Json frames_json(const std::vector<FrameRecord>& frames) {
  Json list = Json::array();
  for (const FrameRecord& f : frames) {
    list.push_back({f.frame, f.max_render_ms, f.min_render_ms, f.frame_ms, f.jobs, f.splits, f.merges, f.bytes_moved,
                    f.events, f.lower_bound_ms, f.device_render_ms, f.scheduler_ms, f.bricks_moved,
                    parts_json(f.parts)});
  }
  return list;
}

std::vector<FrameRecord> frames_from(const Json& list) {
  std::vector<FrameRecord> frames;
  frames.reserve(list.size());
  for (const Json& f : list) {
    FrameRecord r;
    r.frame = f.at(0).get<std::int32_t>();
    r.max_render_ms = f.at(1).get<double>();
    r.min_render_ms = f.at(2).get<double>();
    r.frame_ms = f.at(3).get<double>();
    r.jobs = f.at(4).get<std::int32_t>();
    r.splits = f.at(5).get<std::int32_t>();
    r.merges = f.at(6).get<std::int32_t>();
    r.bytes_moved = f.at(7).get<std::int64_t>();
    r.events = f.at(8).get<std::int64_t>();
    r.lower_bound_ms = f.at(9).get<double>();
    r.device_render_ms = f.at(10).get<std::vector<double>>();
    r.scheduler_ms = f.at(11).get<double>();
    r.bricks_moved = f.at(12).get<std::int32_t>();
    r.parts = parts_from(f.at(13));
    frames.push_back(std::move(r));
  }
  return frames;
}

Json run_json(const RunResult& r) {
  const RunMetrics& m = r.metrics;
  return {
      {"metrics",
       {m.mean_max_render_ms, m.mean_min_render_ms, m.mean_frame_ms, m.redundancy, m.jobs_per_frame, m.frames, m.events,
        m.sim_wall_s, m.setup_wall_s, m.bytes_moved_per_frame, m.mean_scheduler_ms, m.bricks_moved_per_frame}},
      {"frame_parts", parts_json(m.frame_parts)},
      {"job_errors", {m.job_errors, m.job_error_median, m.job_error_p95}},
      {"listing2",
       {r.listing2.rounds, r.listing2.swaps, r.listing2.pairs_searched, r.listing2.work, r.listing2.converged,
        r.listing2.table_too_large}},
      {"effects", r.effects},
      {"reproducible", r.reproducible},
      {"frames", frames_json(r.frames)},
      {"distribution", distribution_ids(r.distribution)},
      {"trace", trace_json(r.trace)}};
}

RunResult run_from(const Json& item) {
  RunResult r;
  RunMetrics& m = r.metrics;
  const Json& v = item.at("metrics");
  m.mean_max_render_ms = v.at(0).get<double>();
  m.mean_min_render_ms = v.at(1).get<double>();
  m.mean_frame_ms = v.at(2).get<double>();
  m.redundancy = v.at(3).get<double>();
  m.jobs_per_frame = v.at(4).get<double>();
  m.frames = v.at(5).get<std::int64_t>();
  m.events = v.at(6).get<std::int64_t>();
  m.sim_wall_s = v.at(7).get<double>();
  m.setup_wall_s = v.at(8).get<double>();
  m.bytes_moved_per_frame = v.at(9).get<double>();
  m.mean_scheduler_ms = v.at(10).get<double>();
  m.bricks_moved_per_frame = v.at(11).get<double>();
  m.frame_parts = parts_from(item.at("frame_parts"));
  if (item.contains("job_errors")) {  // absent in the logs of earlier versions
    const Json& e = item.at("job_errors");
    m.job_errors = e.at(0).get<std::int64_t>();
    m.job_error_median = e.at(1).get<double>();
    m.job_error_p95 = e.at(2).get<double>();
  }
  const Json& l = item.at("listing2");
  OptimizeStats& stats = r.listing2;
  stats.rounds = l.at(0).get<int>();
  stats.swaps = l.at(1).get<std::int64_t>();
  stats.pairs_searched = l.at(2).get<std::int64_t>();
  stats.work = l.at(3).get<std::int64_t>();
  stats.converged = l.at(4).get<bool>();
  stats.table_too_large = l.at(5).get<bool>();
  r.effects = item.at("effects").get<std::vector<std::string>>();
  r.reproducible = item.at("reproducible").get<bool>();
  r.frames = frames_from(item.at("frames"));
  for (const Json& bricks : item.at("distribution")) {
    auto& held = r.distribution.bricks_of.emplace_back();
    for (const Json& b : bricks) held.push_back(BrickId(b.get<std::int32_t>()));
  }
  for (const Json& e : item.at("trace")) {
    r.trace.push_back({static_cast<EngineTraceEvent::Kind>(e.at(0).get<int>()), e.at(1).get<std::int32_t>(),
                       e.at(2).get<std::int32_t>(), SimTime::from_ns(e.at(3).get<std::int64_t>()),
                       SimTime::from_ns(e.at(4).get<std::int64_t>()), e.at(5).get<std::int64_t>()});
  }
  return r;
}

}  // namespace

Json point_record_json(std::size_t index, const PointResult& point) {
  Json seeds = Json::array();
  for (const RunResult* run : seed_runs(point)) seeds.push_back(run_json(*run));
  return {{"index", index}, {"seeds", std::move(seeds)}};
}

Json point_record_json(std::size_t index, const RunResult& run) {
  return {{"index", index}, {"seeds", Json::array({run_json(run)})}};
}

std::size_t point_record_from(const Json& item, PointResult& p) {
  p.per_seed.clear();
  for (const Json& seed : item.at("seeds")) p.per_seed.push_back(run_from(seed));
  if (p.per_seed.empty()) throw std::invalid_argument("a point record without runs");
  p.result = aggregate_seeds(p.per_seed);
  p.finished = true;
  return item.at("index").get<std::size_t>();
}

}  // namespace brickyard
