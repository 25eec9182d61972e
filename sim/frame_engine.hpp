#pragma once
// One frame as a discrete-event simulation. Every device renders its jobs one after another from the frame's start
// (after the scheduler ran); the effects a scene lists add their own events:
//   image_transfer    each finished job's sub-image goes to the compositor node. A node sends its messages one at a
//                     time, in order (its outbound link is never oversubscribed); the receiver's inbound link is
//                     shared fairly by every transfer into it (processor sharing: n concurrent transfers each get
//                     1/n of the bandwidth, finish times recomputed whenever one starts or ends); a message arrives
//                     one latency after its last byte left. Sending overlaps the rendering of the next job. With
//                     direct send (compositors > 1) each job sends every compositor its share of its pixels.
//   compositing       once every sub-image is at the compositor (its own need no transfer) and every device has
//                     finished, the compositor blends all layers: ns_per_pixel_layer × the sum of their pixels.
//   timing_broadcast  a device that finished rendering sends bytes_per_job × its job count to every other node,
//                     queued behind its sub-images, over the same links.
//   brick_upload      a job whose brick no device holds waits for the brick: the constant C, then the brick's
//                     bytes over the device's inbound link (shared like any other transfer into it).
// The frame ends with its last event. An effect that is off adds no events and its state is never sized.
//
// Where the end-to-end time goes (FrameBreakdown) is read off the chain of waits that ends the frame, so that its
// parts add up to the frame's end exactly (integer nanoseconds): the scheduler's run time; then the device that
// finishes rendering last, split into its render time and the rest (waiting for brick uploads); then what the
// compositor still waits for after that: the last sub-image's arrival, its blending, and the messages (timing
// broadcast) still on the wire after the image is done.
#include <cstdint>
#include <limits>
#include <vector>

#include "core/sim_time.hpp"
#include "sim/event_queue.hpp"
#include "sim/network.hpp"

namespace brickyard {

// The effects in the engine's own units. Only the flags that are on are read.
struct EngineParams {
  int devices{1};
  bool image_transfer{false};
  std::int32_t compositor{0};  // also the compositing node when compositing is on without image transfer
  // Direct send: the image is split into this many regions, region k composited on node (compositor + k) % devices;
  // every job sends each compositor its share of its pixels (part k of pixels: pixels·(k+1)/K − pixels·k/K).
  std::int32_t compositors{1};
  std::int64_t bytes_per_pixel{0};
  bool compositing{false};
  double ns_per_pixel_layer{0};
  bool timing_broadcast{false};
  std::int64_t bytes_per_job{0};
  bool brick_upload{false};
  SimTime upload_constant{};
  SimTime latency{};         // per message
  double bytes_per_ns{1.0};  // every node's inbound link
  // The network model (sim/network.hpp): off delivers every message when it is sent; serial gives every transfer
  // the whole inbound link; fair shares it. A transfer never runs faster than flow_bytes_per_ns (LV08's TCP window).
  NetworkModel network_model{NetworkModel::fair};
  double flow_bytes_per_ns{std::numeric_limits<double>::infinity()};
};

// Direct send's share k of `pixels` in `parts` regions: the shares differ by at most one pixel and sum to pixels.
constexpr std::int64_t direct_send_part(std::int64_t pixels, std::int64_t k, std::int64_t parts) {
  return pixels * (k + 1) / parts - pixels * k / parts;
}

struct FrameJob {
  SimTime render;           // on its device (speed already applied)
  std::int64_t pixels{0};   // the job's screen footprint: its sub-image and its compositing layer
  std::int32_t upload{-1};  // the upload this job waits for (index into FramePlan::uploads), or -1
};

struct FrameUpload {
  std::int32_t device{0};
  std::int64_t bytes{0};
};

// What the frame loop decided: device d renders jobs[device_offset[d] .. device_offset[d + 1]) in that order.
struct FramePlan {
  SimTime start;  // rendering starts here (the scheduler's run time, else zero)
  std::vector<std::int32_t> device_offset;
  std::vector<FrameJob> jobs;
  std::vector<FrameUpload> uploads;
};

// One event of a traced frame (FrameEngine::set_trace), what a Gantt chart of the frame draws.
struct EngineTraceEvent {
  enum class Kind : std::uint8_t { job, image, broadcast, upload, composite };
  Kind kind{Kind::job};
  std::int32_t device{0};  // job, composite: the device; a transfer: its receiver
  std::int32_t peer{-1};   // a transfer: its sender (-1: from outside the cluster); a job: its index in the plan
  SimTime start;           // a transfer: when it was queued at the sender
  SimTime end;             // a transfer: its arrival
  std::int64_t bytes{0};
};

// The parts of a frame's end-to-end time, in this order along the frame (see experiments/README.md):
//   schedule     [0, start): the scheduler's run time (scheduler_time effect)
//   render       the render time of the device that finishes rendering last (of those finishing together, the one
//                that rendered longest), render_done = start + render + upload_wait
//   upload_wait  the rest of that device's time from start to render_done: waiting for brick uploads
//   transfer     from render_done to the arrival of the last sub-image at the compositor, where that is later: the
//                part of the image transfers that rendering did not hide (image_transfer)
//   composite    blending at the compositor, which starts when every device is done and every sub-image is there
//   broadcast    from the composited image (or the last arrival) to the frame's last event: the timing broadcast's
//                messages still under way
// Without effects, render is the largest device render time and every other part is zero.
struct FrameBreakdown {
  SimTime schedule, render, upload_wait, transfer, composite, broadcast;
  [[nodiscard]] SimTime total() const { return schedule + render + upload_wait + transfer + composite + broadcast; }
};

struct FrameOutcome {
  SimTime end;                // the frame's last event (or its start when nothing happened)
  FrameBreakdown breakdown;   // breakdown.total() == end
  std::vector<SimTime> busy;  // per device: the sum of its jobs' render times
  std::int64_t bytes_moved{0};
  std::int64_t events{0};  // events that happened (a transfer's superseded finish estimates are not counted)
};

class FrameEngine {
 public:
  // Throws std::invalid_argument for parameters the engine cannot simulate (no devices, a compositor out of range,
  // a non-positive bandwidth).
  explicit FrameEngine(const EngineParams& params);

  // Simulates one frame; the result stays valid until the next call. Reuses all its buffers.
  const FrameOutcome& run(const FramePlan& plan);
  // Appends the events of every following run() to *trace (nullptr: records nothing, the default).
  void set_trace(std::vector<EngineTraceEvent>* trace) { trace_ = trace; }

 private:
  enum class MessageKind : std::uint8_t { image, broadcast, upload };
  struct Message {
    std::int64_t bytes{0};
    std::int32_t src{-1};  // -1: from outside the cluster (a brick upload)
    std::int32_t dst{0};
    std::int32_t next{-1};  // the next message in src's send queue
    std::int32_t upload{-1};
    MessageKind kind{MessageKind::image};
    SimTime queued;  // when send() was called
  };
  struct Transfer {
    double finish{0};  // in the link's virtual bytes
    std::int32_t message{0};
  };
  // A node's inbound link under processor sharing. virtual_bytes is what every active transfer has received since
  // the frame started; a transfer joining at V with b bytes is done when virtual_bytes reaches V + b.
  // Its next finish is the timer slot devices + node, set again whenever a transfer starts or ends.
  struct Link {
    double virtual_bytes{0};
    SimTime last;
    std::vector<Transfer> active;  // min-heap on (finish, message)
  };

  // Min-heap order of a link's transfers; equal finish tags end in message order.
  struct FinishesLater {
    bool operator()(const Transfer& a, const Transfer& b) const {
      return a.finish != b.finish ? a.finish > b.finish : a.message > b.message;
    }
  };

  void handle(const Event& e);
  void start_next_job(std::int32_t device, SimTime t);
  void device_finished(std::int32_t device, SimTime t);
  void maybe_composite(std::int32_t region, SimTime t);
  void fill_breakdown();
  void send(std::int32_t src, std::int32_t dst, std::int64_t bytes, MessageKind kind, std::int32_t upload, SimTime t);
  void transmit_head(std::int32_t node, SimTime t);
  void join_link(std::int32_t node, std::int32_t message, SimTime t);
  void advance(Link& link, SimTime t) const;
  [[nodiscard]] double flow_rate(const Link& link) const;  // bytes per ns of each active transfer
  void reschedule(std::int32_t node, SimTime t);
  void data_sent(std::int32_t message, SimTime t);
  void arrived(std::int32_t message, SimTime t);

  EngineParams params_;
  bool network_{false};
  bool plain_sharing_{true};  // fair sharing without a rate cap: the original arithmetic, bit for bit
  EventQueue queue_;
  FrameOutcome out_;
  const FramePlan* plan_{nullptr};
  std::vector<EngineTraceEvent>* trace_{nullptr};

  std::vector<std::int32_t> next_job_;  // per device: index into plan jobs
  std::vector<std::int32_t> waiting_;   // per device: the upload it waits for, or -1
  std::int32_t devices_done_{0};
  // For the breakdown: the device that finished rendering last and when; the last sub-image's arrival at any
  // compositor; the end of the last region's compositing.
  std::int32_t last_device_{-1};
  SimTime render_done_, images_done_, composite_done_;
  // Per compositing region (one without direct send), sized only when image transfer or compositing is on.
  struct Region {
    std::int64_t images_expected{0}, images_arrived{0}, layer_pixels{0};
    bool composite_started{false};
  };
  std::vector<Region> regions_;
  [[nodiscard]] std::int32_t compositor_node(std::int32_t region) const {
    return (params_.compositor + region) % params_.devices;
  }
  [[nodiscard]] std::int32_t region_of(std::int32_t node) const {  // -1: not a compositor
    const std::int32_t k = (node - params_.compositor + params_.devices) % params_.devices;
    return k < params_.compositors ? k : -1;
  }

  // Network state, sized only when an effect uses the network.
  std::vector<Message> messages_;
  std::vector<std::int32_t> queue_head_, queue_tail_;  // per node: its send queue (head is being sent)
  std::vector<Link> links_;                            // per node: its inbound link
  std::vector<std::uint8_t> uploaded_;                 // per upload
};

}  // namespace brickyard
