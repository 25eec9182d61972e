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

struct FrameOutcome {
  SimTime end;                // the frame's last event (or its start when nothing happened)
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

 private:
  enum class MessageKind : std::uint8_t { image, broadcast, upload };
  struct Message {
    std::int64_t bytes{0};
    std::int32_t src{-1};  // -1: from outside the cluster (a brick upload)
    std::int32_t dst{0};
    std::int32_t next{-1};  // the next message in src's send queue
    std::int32_t upload{-1};
    MessageKind kind{MessageKind::image};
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

  std::vector<std::int32_t> next_job_;  // per device: index into plan jobs
  std::vector<std::int32_t> waiting_;   // per device: the upload it waits for, or -1
  std::int32_t devices_done_{0};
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
