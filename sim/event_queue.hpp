#pragma once
// The discrete-event engine's queue: a binary min-heap of small POD events over one vector that is reused from
// frame to frame, so pushing and popping never allocate once the vector has grown to a frame's peak size.
// Events are ordered by (time, insertion sequence): events at equal times pop in the order they were pushed, so a
// run is reproducible bit for bit whatever the heap does internally.
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/sim_time.hpp"

namespace brickyard {

// The closed set of things that happen inside a simulated frame (sim/frame_engine.hpp gives their meaning).
enum class EventKind : std::uint8_t {
  job_done,        // a = device: the device finished rendering its current job
  upload_ready,    // a = upload: the constant part C of a brick upload has elapsed; its transfer starts
  link_done,       // a = receiving node, b = link generation: the link's next transfer has sent its last byte
  arrival,         // a = message: a message's last byte reached its receiver (after the latency)
  composite_done,  // the compositor finished blending every sub-image
};

struct Event {
  SimTime time;
  std::uint64_t seq{0};
  EventKind kind{EventKind::job_done};
  std::int32_t a{0};
  std::int32_t b{0};
};

class EventQueue {
 public:
  // Empties the queue and sets the clock back to zero; keeps the vector's capacity.
  void reset() {
    heap_.clear();
    now_ = SimTime::zero();
    next_seq_ = 0;
  }

  // Throws std::invalid_argument for an event before the current time: the past cannot be changed.
  void push(SimTime time, EventKind kind, std::int32_t a = 0, std::int32_t b = 0) {
    if (time < now_) {
      throw std::invalid_argument("event queue: event at " + std::to_string(time.ns()) +
                                  " ns is before the current time " + std::to_string(now_.ns()) + " ns");
    }
    heap_.push_back(Event{time, next_seq_++, kind, a, b});
    std::push_heap(heap_.begin(), heap_.end(), later);
  }

  [[nodiscard]] bool empty() const { return heap_.empty(); }
  [[nodiscard]] std::size_t size() const { return heap_.size(); }
  [[nodiscard]] SimTime now() const { return now_; }

  // Removes the earliest event (ties: the one pushed first) and advances the clock to its time. Precondition:
  // !empty().
  Event pop() {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    const Event e = heap_.back();
    heap_.pop_back();
    now_ = e.time;
    return e;
  }

 private:
  // The heap's order: "a pops after b".
  static bool later(const Event& a, const Event& b) { return a.time != b.time ? a.time > b.time : a.seq > b.seq; }

  std::vector<Event> heap_;
  SimTime now_{};
  std::uint64_t next_seq_{0};
};

}  // namespace brickyard
