#include "sim/frame_replay.hpp"

#include <atomic>
#include <stdexcept>

namespace brickyard {

namespace {
std::atomic<FrameReplayerFactory> g_factory{nullptr};
}  // namespace

void register_frame_replayer(FrameReplayerFactory factory) { g_factory.store(factory); }

bool has_frame_replayer() { return g_factory.load() != nullptr; }

std::unique_ptr<FrameReplayer> make_frame_replayer(const EngineParams& engine, const NetworkParams& network) {
  const FrameReplayerFactory factory = g_factory.load();
  if (factory == nullptr) {
    throw std::invalid_argument(
        "cluster.network.model: expected a model of this build (off, serial, fair; simgrid needs a build that "
        "found SimGrid, libsimgrid-dev), got simgrid");
  }
  return factory(engine, network);
}

}  // namespace brickyard
