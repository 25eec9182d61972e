#pragma once
// The reference network model: a frame's transfers replayed in SimGrid (s4u), one host per device. Built only where
// SimGrid is found (BRICKYARD_HAVE_SIMGRID); the core simulator never depends on it.
//
// The replay follows the frame plan as FrameEngine does: each device sleeps through its jobs' render times in order
// (waiting first for a brick upload where a job needs one); a finished job's sub-image goes to the compositor as an
// asynchronous message (a device's messages in flight share its uplink, where ours sends them one after another);
// a device that finished sends its timing broadcast to every other node; the compositor blends once every sub-image
// arrived and every device finished (with direct send, each compositor its region's shares). Every receive is posted
// when the frame starts, so a transfer starts when it is sent. SimGrid shares links by max-min fairness over whole
// routes.
//
// Platform: a full zone with an explicit route between every pair of hosts. Node i has a split-duplex link of the
// network's bandwidth and half its latency (a route crosses two, so a message sees latency_us once);
//   star      i -> j: [i up, j down]
//   backbone  i -> j: [i up, backbone (backbone_gbps, shared by every route, no latency), j down]
//   fat_tree  i -> j in the same leaf (i / leaf_size): [i up, j down]; else [i up, leaf(i) up, leaf(j) down, j down]
//             with one split-duplex uplink of uplink_gbps per leaf.
// Brick uploads come from one more host behind a link of unlimited bandwidth and half the latency.
// factors none: SimGrid's CM02 model with network/TCP-gamma 0 and no cross traffic (the fluid model); lv08: its LV08
// model with SimGrid's defaults (latency × 13.01, bandwidth × 0.97, weight-S 20537, TCP-gamma 4 MiB, and cross
// traffic: 5% of each flow's rate on the reverse route, which a shared backbone feels).
//
// One SimGrid engine per replayer; SimGrid allows one at a time per process, so a replayer holds a process-wide
// lock for its lifetime (points with the simgrid model run one after another).
#include <memory>

#include "sim/frame_replay.hpp"

namespace brickyard {

std::unique_ptr<FrameReplayer> make_simgrid_replayer(const EngineParams& engine, const NetworkParams& network);

}  // namespace brickyard
