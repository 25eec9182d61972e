#pragma once
// The discrete-event engine's queue. Events are ordered by (time, insertion sequence): events at equal times pop in
// the order they were pushed, so a run is reproducible bit for bit whatever the data structures do internally.
// Three lanes share one sequence counter:
//   push           a binary min-heap, for events in any order;
//   push_in_order  a FIFO, for a stream whose times never decrease (a constant delay after the current time, such
//                  as message arrivals): no sifting at all;
//   set_timer      one pending event per numbered slot (a device's current job, a link's next finish), kept in an
//                  indexed min-heap: setting a slot again replaces its event in place, so nothing goes stale.
// All are vectors reused from frame to frame: once they have grown to a frame's peak size nothing allocates.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/sim_time.hpp"

namespace brickyard {

// The closed set of things that happen inside a simulated frame (sim/frame_engine.hpp gives their meaning).
enum class EventKind : std::uint8_t {
  job_done,        // a = device: the device finished rendering its current job
  upload_ready,    // a = upload: the constant part C of a brick upload has elapsed; its transfer starts
  link_done,       // a = receiving node: the link's first transfer has sent its last byte
  arrival,         // a = message: a message's last byte reached its receiver (after the latency)
  composite_done,  // the compositor finished blending every sub-image
};

struct Event {
  SimTime time;
  std::uint32_t seq{0};
  EventKind kind{EventKind::job_done};
  std::int32_t a{0};
  std::int32_t b{0};
};

class EventQueue {
 public:
  // Empties the queue, sets the clock back to zero and provides timer slots [0, timers); keeps the capacity.
  void reset(std::int32_t timers = 0) {
    heap_.clear();
    fifo_.clear();
    fifo_head_ = 0;
    timer_heap_.clear();
    timer_.resize(static_cast<std::size_t>(timers));
    timer_pos_.assign(static_cast<std::size_t>(timers), -1);
    now_ = SimTime::zero();
    next_seq_ = 0;
  }

  // Throws std::invalid_argument for an event before the current time: the past cannot be changed.
  void push(SimTime time, EventKind kind, std::int32_t a = 0, std::int32_t b = 0) {
    heap_.push_back(make(time, kind, a, b));
    std::push_heap(heap_.begin(), heap_.end(), Later{});
  }

  // The same for an event no earlier than any other pushed this way since the last reset (throws otherwise).
  void push_in_order(SimTime time, EventKind kind, std::int32_t a = 0, std::int32_t b = 0) {
    if (fifo_head_ < fifo_.size() && time < fifo_.back().time) {
      throw std::invalid_argument("event queue: in-order event at " + std::to_string(time.ns()) +
                                  " ns is before the previous one at " + std::to_string(fifo_.back().time.ns()) +
                                  " ns");
    }
    fifo_.push_back(make(time, kind, a, b));
  }

  // Makes the event the slot's only pending one (replacing any), ordered as if pushed now.
  void set_timer(std::int32_t slot, SimTime time, EventKind kind, std::int32_t a = 0, std::int32_t b = 0) {
    const auto s = static_cast<std::size_t>(slot);
    timer_[s] = make(time, kind, a, b);
    std::int32_t p = timer_pos_[s];
    if (p < 0) {
      p = static_cast<std::int32_t>(timer_heap_.size());
      timer_heap_.push_back(slot);
      timer_pos_[s] = p;
    }
    sift_up(sift_down(p));
  }
  // Removes the slot's pending event, if any.
  void cancel_timer(std::int32_t slot) {
    const std::int32_t p = timer_pos_[static_cast<std::size_t>(slot)];
    if (p >= 0) remove_timer_at(p);
  }

  [[nodiscard]] bool empty() const { return heap_.empty() && fifo_head_ == fifo_.size() && timer_heap_.empty(); }
  [[nodiscard]] std::size_t size() const { return heap_.size() + (fifo_.size() - fifo_head_) + timer_heap_.size(); }
  [[nodiscard]] SimTime now() const { return now_; }

  // Removes the earliest event (ties: the one pushed first) and advances the clock to its time. Precondition:
  // !empty().
  Event pop() {
    enum class Lane { heap, fifo, timer } lane = Lane::heap;
    const Event* best = heap_.empty() ? nullptr : &heap_.front();
    if (fifo_head_ < fifo_.size() && (best == nullptr || Later{}(*best, fifo_[fifo_head_]))) {
      best = &fifo_[fifo_head_];
      lane = Lane::fifo;
    }
    if (!timer_heap_.empty()) {
      const Event& t = timer_[static_cast<std::size_t>(timer_heap_.front())];
      if (best == nullptr || Later{}(*best, t)) lane = Lane::timer;
    }
    Event e;
    switch (lane) {
      case Lane::heap:
        std::pop_heap(heap_.begin(), heap_.end(), Later{});
        e = heap_.back();
        heap_.pop_back();
        break;
      case Lane::fifo:
        e = fifo_[fifo_head_++];
        if (fifo_head_ == fifo_.size()) {
          fifo_.clear();
          fifo_head_ = 0;
        }
        break;
      case Lane::timer:
        e = timer_[static_cast<std::size_t>(timer_heap_.front())];
        remove_timer_at(0);
        break;
    }
    now_ = e.time;
    return e;
  }

 private:
  // "a pops after b".
  struct Later {
    bool operator()(const Event& a, const Event& b) const { return a.time != b.time ? a.time > b.time : a.seq > b.seq; }
  };

  Event make(SimTime time, EventKind kind, std::int32_t a, std::int32_t b) {
    if (time < now_) {
      throw std::invalid_argument("event queue: event at " + std::to_string(time.ns()) +
                                  " ns is before the current time " + std::to_string(now_.ns()) + " ns");
    }
    if (next_seq_ == std::numeric_limits<std::uint32_t>::max()) {
      throw std::invalid_argument("event queue: more than 2^32 - 1 events since the last reset");
    }
    return Event{time, next_seq_++, kind, a, b};
  }

  [[nodiscard]] bool timer_later(std::int32_t p, std::int32_t q) const {
    return Later{}(timer_[static_cast<std::size_t>(timer_heap_[static_cast<std::size_t>(p)])],
                   timer_[static_cast<std::size_t>(timer_heap_[static_cast<std::size_t>(q)])]);
  }
  void timer_swap(std::int32_t p, std::int32_t q) {
    std::swap(timer_heap_[static_cast<std::size_t>(p)], timer_heap_[static_cast<std::size_t>(q)]);
    timer_pos_[static_cast<std::size_t>(timer_heap_[static_cast<std::size_t>(p)])] = p;
    timer_pos_[static_cast<std::size_t>(timer_heap_[static_cast<std::size_t>(q)])] = q;
  }
  std::int32_t sift_up(std::int32_t p) {
    while (p > 0 && timer_later((p - 1) / 2, p)) {
      timer_swap(p, (p - 1) / 2);
      p = (p - 1) / 2;
    }
    return p;
  }
  std::int32_t sift_down(std::int32_t p) {
    const auto n = static_cast<std::int32_t>(timer_heap_.size());
    for (;;) {
      std::int32_t c = 2 * p + 1;
      if (c >= n) return p;
      if (c + 1 < n && timer_later(c, c + 1)) ++c;
      if (!timer_later(p, c)) return p;
      timer_swap(p, c);
      p = c;
    }
  }
  void remove_timer_at(std::int32_t p) {
    const auto last = static_cast<std::int32_t>(timer_heap_.size()) - 1;
    timer_pos_[static_cast<std::size_t>(timer_heap_[static_cast<std::size_t>(p)])] = -1;
    if (p != last) {
      timer_heap_[static_cast<std::size_t>(p)] = timer_heap_[static_cast<std::size_t>(last)];
      timer_pos_[static_cast<std::size_t>(timer_heap_[static_cast<std::size_t>(p)])] = p;
    }
    timer_heap_.pop_back();
    if (p != last) sift_up(sift_down(p));
  }

  std::vector<Event> heap_;
  std::vector<Event> fifo_;
  std::size_t fifo_head_{0};
  std::vector<Event> timer_;              // per slot: its pending event (valid while timer_pos_ >= 0)
  std::vector<std::int32_t> timer_pos_;   // per slot: its place in timer_heap_, or -1
  std::vector<std::int32_t> timer_heap_;  // slots, min-heap on their events
  SimTime now_{};
  std::uint32_t next_seq_{0};
};

}  // namespace brickyard
