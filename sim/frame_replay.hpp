#pragma once
// A frame simulated by another simulator instead of FrameEngine: the reference network model
// (cluster.network.model = simgrid). sim/ only knows the interface; a program that links a reference
// (sim/simgrid/, built where SimGrid is found) registers its factory once at start-up, before any simulation runs.
#include <memory>

#include "sim/frame_engine.hpp"
#include "sim/network.hpp"

namespace brickyard {

class FrameReplayer {
 public:
  virtual ~FrameReplayer() = default;
  // The same plan, the same effects as FrameEngine::run; the result stays valid until the next call.
  virtual const FrameOutcome& run(const FramePlan& plan) = 0;
};

// engine: the effects in engine units (latency and bandwidth without factors); network: the scene's network.
using FrameReplayerFactory = std::unique_ptr<FrameReplayer> (*)(const EngineParams& engine,
                                                                const NetworkParams& network);

void register_frame_replayer(FrameReplayerFactory factory);
[[nodiscard]] bool has_frame_replayer();
// Both throw std::invalid_argument ("cluster.network.model: ...") when no reference is registered.
void require_frame_replayer();
std::unique_ptr<FrameReplayer> make_frame_replayer(const EngineParams& engine, const NetworkParams& network);

}  // namespace brickyard
