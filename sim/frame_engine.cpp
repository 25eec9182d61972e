#include "sim/frame_engine.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace brickyard {

FrameEngine::FrameEngine(const EngineParams& params) : params_(params) {
  if (params.devices < 1) throw std::invalid_argument("devices: expected >= 1, got " + std::to_string(params.devices));
  if (params.compositor < 0 || params.compositor >= params.devices) {
    throw std::invalid_argument("compositor: expected a device id in [0, " + std::to_string(params.devices) +
                                "), got " + std::to_string(params.compositor));
  }
  network_ = params.image_transfer || params.timing_broadcast || params.brick_upload;
  if (network_ && !(params.bytes_per_ns > 0 && std::isfinite(params.bytes_per_ns))) {
    throw std::invalid_argument("network bandwidth: expected > 0, got " + std::to_string(params.bytes_per_ns));
  }
  if (network_ && !(params.flow_bytes_per_ns > 0)) {
    throw std::invalid_argument("flow rate cap: expected > 0, got " + std::to_string(params.flow_bytes_per_ns));
  }
  if (params.network_model == NetworkModel::simgrid) {
    throw std::invalid_argument("network model simgrid: replayed outside the engine (sim/frame_replay.hpp)");
  }
  plain_sharing_ = params.network_model == NetworkModel::fair && std::isinf(params.flow_bytes_per_ns);
  if (params.compositors < 1 || params.compositors > params.devices) {
    throw std::invalid_argument("compositors: expected a count in [1, " + std::to_string(params.devices) + "], got " +
                                std::to_string(params.compositors));
  }
  const auto n = static_cast<std::size_t>(params.devices);
  if (params.image_transfer || params.compositing) regions_.resize(static_cast<std::size_t>(params.compositors));
  next_job_.resize(n);
  waiting_.resize(n);
  out_.busy.resize(n);
  if (network_) {
    queue_head_.resize(n);
    queue_tail_.resize(n);
    links_.resize(n);
  }
}

const FrameOutcome& FrameEngine::run(const FramePlan& plan) {
  if (plan.device_offset.size() != static_cast<std::size_t>(params_.devices) + 1) {
    throw std::invalid_argument("frame plan: expected " + std::to_string(params_.devices + 1) +
                                " device offsets, got " + std::to_string(plan.device_offset.size()));
  }
  plan_ = &plan;
  queue_.reset(network_ ? 2 * params_.devices : params_.devices);  // timers: devices' jobs, then links
  out_.end = plan.start;
  out_.bytes_moved = 0;
  out_.events = 0;
  std::fill(out_.busy.begin(), out_.busy.end(), SimTime::zero());
  std::fill(waiting_.begin(), waiting_.end(), -1);
  devices_done_ = 0;
  last_device_ = -1;
  render_done_ = images_done_ = composite_done_ = plan.start;
  const auto parts = static_cast<std::int64_t>(regions_.size());
  for (std::size_t k = 0; k < regions_.size(); ++k) {
    Region& r = regions_[k];
    r = Region{};
    if (params_.compositing) {
      for (const FrameJob& j : plan.jobs)
        r.layer_pixels += direct_send_part(j.pixels, static_cast<std::int64_t>(k), parts);
    }
    if (params_.image_transfer) {
      const auto c = static_cast<std::size_t>(compositor_node(static_cast<std::int32_t>(k)));
      r.images_expected =
          static_cast<std::int64_t>(plan.jobs.size()) - (plan.device_offset[c + 1] - plan.device_offset[c]);
    }
  }
  if (network_) {
    messages_.clear();
    std::fill(queue_head_.begin(), queue_head_.end(), -1);
    std::fill(queue_tail_.begin(), queue_tail_.end(), -1);
    for (Link& l : links_) {
      l.virtual_bytes = 0;
      l.last = plan.start;
      l.active.clear();
    }
  }
  if (params_.brick_upload) {
    uploaded_.assign(plan.uploads.size(), 0);
    for (std::size_t u = 0; u < plan.uploads.size(); ++u) {
      queue_.push(plan.start + params_.upload_constant, EventKind::upload_ready, static_cast<std::int32_t>(u));
    }
  } else if (!plan.uploads.empty()) {
    throw std::invalid_argument("frame plan: uploads without the brick_upload effect");
  }

  for (std::int32_t d = 0; d < params_.devices; ++d) {
    next_job_[static_cast<std::size_t>(d)] = plan.device_offset[static_cast<std::size_t>(d)];
    start_next_job(d, plan.start);
  }
  while (!queue_.empty()) {
    const Event e = queue_.pop();
    handle(e);
    ++out_.events;
    out_.end = e.time;
  }
  fill_breakdown();
  plan_ = nullptr;
  return out_;
}

void FrameEngine::handle(const Event& e) {
  switch (e.kind) {
    case EventKind::job_done: {
      const auto d = static_cast<std::size_t>(e.a);
      const FrameJob& job = plan_->jobs[static_cast<std::size_t>(next_job_[d])];
      out_.busy[d] += job.render;
      if (trace_ != nullptr) {
        trace_->push_back({EngineTraceEvent::Kind::job, e.a, next_job_[d], e.time - job.render, e.time, 0});
      }
      // A compositor's own share is already where it is blended (and not in its images_expected). With several
      // compositors a device sends its shares in staggered order, starting after its own position.
      if (params_.image_transfer) {
        const std::int32_t parts = params_.compositors;
        for (std::int32_t i = 0; i < parts; ++i) {
          const std::int32_t k = (e.a + i) % parts;
          const std::int32_t node = compositor_node(k);
          if (node == e.a) continue;
          send(e.a, node, direct_send_part(job.pixels, k, parts) * params_.bytes_per_pixel, MessageKind::image, -1,
               e.time);
        }
      }
      ++next_job_[d];
      start_next_job(e.a, e.time);
      return;
    }
    case EventKind::upload_ready: {
      const FrameUpload& u = plan_->uploads[static_cast<std::size_t>(e.a)];
      send(-1, u.device, u.bytes, MessageKind::upload, e.a, e.time);
      return;
    }
    case EventKind::link_done: {
      const auto node = static_cast<std::size_t>(e.a);
      Link& link = links_[node];
      advance(link, e.time);
      std::pop_heap(link.active.begin(), link.active.end(), FinishesLater{});
      const Transfer done = link.active.back();
      link.active.pop_back();
      // Finish times are rounded up to whole nanoseconds, so the link may be a hair past the tag; never before it.
      link.virtual_bytes = std::max(link.virtual_bytes, done.finish);
      reschedule(e.a, e.time);
      data_sent(done.message, e.time);
      return;
    }
    case EventKind::arrival:
      arrived(e.a, e.time);
      return;
    case EventKind::composite_done:  // the frame's image is done: nothing follows
      return;
  }
}

void FrameEngine::start_next_job(std::int32_t device, SimTime t) {
  const auto d = static_cast<std::size_t>(device);
  const std::int32_t j = next_job_[d];
  if (j == plan_->device_offset[d + 1]) {
    device_finished(device, t);
    return;
  }
  const FrameJob& job = plan_->jobs[static_cast<std::size_t>(j)];
  if (job.upload >= 0 && !uploaded_[static_cast<std::size_t>(job.upload)]) {
    waiting_[d] = job.upload;
    return;
  }
  queue_.set_timer(device, t + job.render, EventKind::job_done, device);
}

void FrameEngine::device_finished(std::int32_t device, SimTime t) {
  ++devices_done_;
  // Devices finish in time order; of those finishing together the one that rendered longest (then the lowest id,
  // which finishes first at plan.start) ends the chain, so that the least of it is waiting.
  const auto d = static_cast<std::size_t>(device);
  if (last_device_ < 0 || t > render_done_ ||
      (t == render_done_ && out_.busy[d] > out_.busy[static_cast<std::size_t>(last_device_)])) {
    last_device_ = device;
    render_done_ = t;
  }
  if (params_.timing_broadcast) {
    const std::int64_t bytes = params_.bytes_per_job * (plan_->device_offset[d + 1] - plan_->device_offset[d]);
    // Staggered order (device + 1, device + 2, ...) so that the nodes do not all send to node 0 first.
    for (std::int32_t k = 1; k < params_.devices; ++k) {
      send(device, (device + k) % params_.devices, bytes, MessageKind::broadcast, -1, t);
    }
  }
  for (std::int32_t k = 0; k < static_cast<std::int32_t>(regions_.size()); ++k) maybe_composite(k, t);
}

void FrameEngine::maybe_composite(std::int32_t region, SimTime t) {
  Region& r = regions_[static_cast<std::size_t>(region)];
  if (!params_.compositing || r.composite_started || devices_done_ < params_.devices) return;
  if (params_.image_transfer && r.images_arrived < r.images_expected) return;
  r.composite_started = true;
  const SimTime ns = SimTime::from_ns_rounded(params_.ns_per_pixel_layer * static_cast<double>(r.layer_pixels));
  composite_done_ = std::max(composite_done_, t + ns);
  queue_.push(t + ns, EventKind::composite_done);
  if (trace_ != nullptr) {
    trace_->push_back({EngineTraceEvent::Kind::composite, compositor_node(region), -1, t, t + ns, 0});
  }
}

void FrameEngine::fill_breakdown() {
  FrameBreakdown& b = out_.breakdown;
  const SimTime start = plan_->start;
  b.schedule = start;
  // Every device finishes (a device without jobs at start), so last_device_ is set.
  b.render = out_.busy[static_cast<std::size_t>(last_device_)];
  b.upload_wait = render_done_ - start - b.render;
  const SimTime images = std::max(render_done_, images_done_);
  b.transfer = images - render_done_;
  const SimTime composited = params_.compositing ? composite_done_ : images;
  b.composite = composited - images;
  b.broadcast = out_.end - composited;
}

void FrameEngine::send(std::int32_t src, std::int32_t dst, std::int64_t bytes, MessageKind kind, std::int32_t upload,
                       SimTime t) {
  const auto m = static_cast<std::int32_t>(messages_.size());
  messages_.push_back(Message{bytes, src, dst, -1, upload, kind, t});
  if (params_.network_model == NetworkModel::off) {
    queue_.push_in_order(t, EventKind::arrival, m);
    return;
  }
  if (src < 0) {
    if (bytes > 0) {
      join_link(dst, m, t);
    } else {
      queue_.push_in_order(t + params_.latency, EventKind::arrival, m);
    }
    return;
  }
  const auto s = static_cast<std::size_t>(src);
  if (queue_head_[s] < 0) {
    queue_head_[s] = m;
    queue_tail_[s] = m;
    transmit_head(src, t);
  } else {
    messages_[static_cast<std::size_t>(queue_tail_[s])].next = m;
    queue_tail_[s] = m;
  }
}

void FrameEngine::transmit_head(std::int32_t node, SimTime t) {
  const auto n = static_cast<std::size_t>(node);
  while (queue_head_[n] >= 0) {
    const std::int32_t m = queue_head_[n];
    const Message& msg = messages_[static_cast<std::size_t>(m)];
    if (msg.bytes > 0) {
      join_link(msg.dst, m, t);
      return;
    }
    queue_.push_in_order(t + params_.latency, EventKind::arrival, m);  // nothing to send: only the latency
    queue_head_[n] = msg.next;
  }
  queue_tail_[n] = -1;
}

void FrameEngine::join_link(std::int32_t node, std::int32_t message, SimTime t) {
  Link& link = links_[static_cast<std::size_t>(node)];
  advance(link, t);
  const double bytes = static_cast<double>(messages_[static_cast<std::size_t>(message)].bytes);
  link.active.push_back(Transfer{link.virtual_bytes + bytes, message});
  std::push_heap(link.active.begin(), link.active.end(), FinishesLater{});
  reschedule(node, t);
}

double FrameEngine::flow_rate(const Link& link) const {
  const double link_share = params_.network_model == NetworkModel::serial
                                ? params_.bytes_per_ns
                                : params_.bytes_per_ns / static_cast<double>(link.active.size());
  return std::min(link_share, params_.flow_bytes_per_ns);
}

void FrameEngine::advance(Link& link, SimTime t) const {
  if (!link.active.empty()) {
    const auto dt = static_cast<double>((t - link.last).ns());
    link.virtual_bytes +=
        plain_sharing_ ? dt * params_.bytes_per_ns / static_cast<double>(link.active.size()) : dt * flow_rate(link);
  }
  link.last = t;
}

void FrameEngine::reschedule(std::int32_t node, SimTime t) {
  const Link& link = links_[static_cast<std::size_t>(node)];
  const std::int32_t timer = params_.devices + node;
  if (link.active.empty()) {
    queue_.cancel_timer(timer);
    return;
  }
  const double remaining = std::max(0.0, link.active.front().finish - link.virtual_bytes);
  const double ns =
      std::ceil(plain_sharing_ ? remaining * static_cast<double>(link.active.size()) / params_.bytes_per_ns
                               : remaining / flow_rate(link));
  queue_.set_timer(timer, t + SimTime::from_ns_rounded(ns), EventKind::link_done, node);
}

void FrameEngine::data_sent(std::int32_t message, SimTime t) {
  const Message& msg = messages_[static_cast<std::size_t>(message)];
  queue_.push_in_order(t + params_.latency, EventKind::arrival, message);
  if (msg.src >= 0) {
    const auto s = static_cast<std::size_t>(msg.src);
    queue_head_[s] = msg.next;
    transmit_head(msg.src, t);
  }
}

void FrameEngine::arrived(std::int32_t message, SimTime t) {
  const Message& msg = messages_[static_cast<std::size_t>(message)];
  out_.bytes_moved += msg.bytes;
  if (trace_ != nullptr) {
    constexpr EngineTraceEvent::Kind kinds[] = {EngineTraceEvent::Kind::image, EngineTraceEvent::Kind::broadcast,
                                                EngineTraceEvent::Kind::upload};
    trace_->push_back({kinds[static_cast<int>(msg.kind)], msg.dst, msg.src, msg.queued, t, msg.bytes});
  }
  switch (msg.kind) {
    case MessageKind::image:
      ++regions_[static_cast<std::size_t>(region_of(msg.dst))].images_arrived;
      images_done_ = t;
      maybe_composite(region_of(msg.dst), t);
      break;
    case MessageKind::broadcast:
      break;
    case MessageKind::upload: {
      uploaded_[static_cast<std::size_t>(msg.upload)] = 1;
      const auto d = static_cast<std::size_t>(msg.dst);
      if (waiting_[d] == msg.upload) {
        waiting_[d] = -1;
        start_next_job(msg.dst, t);
      }
      break;
    }
  }
}

}  // namespace brickyard
