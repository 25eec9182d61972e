#include "sim/frame_replay.hpp"

#include <atomic>
#include <stdexcept>

namespace brickyard {

namespace {
std::atomic<FrameReplayerFactory> g_factory{nullptr};
}  // namespace

void register_frame_replayer(FrameReplayerFactory factory) { g_factory.store(factory); }

bool has_frame_replayer() { return g_factory.load() != nullptr; }

void require_frame_replayer() {
  if (!has_frame_replayer()) {
    throw std::invalid_argument(
        "cluster.network.model: expected a model of this build (off, serial, fair; simgrid needs a build that "
        "found SimGrid, libsimgrid-dev), got simgrid");
  }
}

std::unique_ptr<FrameReplayer> make_frame_replayer(const EngineParams& engine, const NetworkParams& network) {
  require_frame_replayer();
  return g_factory.load()(engine, network);
}

}  // namespace brickyard
