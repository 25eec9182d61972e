#include "sim/simgrid/simgrid_replay.hpp"

#include <xbt/log.h>
#include <simgrid/s4u.hpp>

#include <cmath>
#include <mutex>
#include <string>
#include <vector>

namespace brickyard {

namespace {

namespace sg4 = simgrid::s4u;

std::mutex& engine_mutex() {
  static std::mutex m;
  return m;
}

double seconds(SimTime t) { return static_cast<double>(t.ns()) * 1e-9; }

class SimGridReplayer final : public FrameReplayer {
 public:
  SimGridReplayer(const EngineParams& p, const NetworkParams& n) : lock_(engine_mutex()), p_(p) {
    xbt_log_control_set("root.thresh:critical");
    static char name[] = "brickyard-simgrid";
    static char* argv[] = {name, nullptr};
    int argc = 1;
    engine_ = std::make_unique<sg4::Engine>(&argc, argv);
    configure(n.factors);
    build_platform(n);
    out_.busy.resize(static_cast<std::size_t>(p.devices));
  }

  // SimGrid fixes its network model once per process, so every replayer uses CM02 and sets the factors LV08 would
  // (SimGrid's LV08 is CM02 with these four values and cross traffic on; with none it is the fluid model: no TCP
  // window, no cross traffic).
  static void configure(NetworkFactors factors) {
    static bool model_set = false;
    if (!model_set) sg4::Engine::set_config("network/model:CM02");
    model_set = true;
    const bool lv08 = factors == NetworkFactors::lv08;
    sg4::Engine::set_config("network/latency-factor", lv08 ? kLv08LatencyFactor : 1.0);
    sg4::Engine::set_config("network/bandwidth-factor", lv08 ? kLv08BandwidthFactor : 1.0);
    sg4::Engine::set_config("network/weight-S", lv08 ? kLv08WeightS : 0.0);
    sg4::Engine::set_config("network/TCP-gamma", lv08 ? kLv08TcpGammaBytes : 0.0);
    sg4::Engine::set_config("network/crosstraffic", lv08);  // 5% of a flow's rate backwards (ACKs), SimGrid's default
  }

  const FrameOutcome& run(const FramePlan& plan) override {
    plan_ = &plan;
    const auto n = static_cast<std::size_t>(p_.devices);
    out_.bytes_moved = 0;
    out_.events = 0;
    for (std::size_t d = 0; d < n; ++d) {
      SimTime busy = SimTime::zero();
      for (std::int32_t j = plan.device_offset[d]; j < plan.device_offset[d + 1]; ++j) {
        busy += plan.jobs[static_cast<std::size_t>(j)].render;
      }
      out_.busy[d] = busy;
    }
    t0_ = sg4::Engine::get_clock();
    spawn_frame();
    engine_->run();
    const double span_ns = (sg4::Engine::get_clock() - t0_) * 1e9;
    out_.end = SimTime::from_ns_rounded(std::max(span_ns, static_cast<double>(plan.start.ns())));
    plan_ = nullptr;
    return out_;
  }

 private:
  void build_platform(const NetworkParams& n) {
    const double bw = n.bandwidth_gbps * 1e9 / 8.0;  // bytes per second
    const double half_latency = n.latency_us * 1e-6 / 2.0;
    auto* zone = sg4::create_full_zone("brickyard");
    std::vector<sg4::Link*> node_links;
    for (int d = 0; d < p_.devices; ++d) {
      const std::string id = std::to_string(d);
      hosts_.push_back(zone->create_host("node" + id, 1e9));
      node_links.push_back(zone->create_split_duplex_link("link" + id, bw)->set_latency(half_latency));
    }
    sg4::Link* backbone = nullptr;
    if (n.topology == NetworkTopology::backbone) {
      backbone = zone->create_link("backbone", n.backbone_gbps * 1e9 / 8.0)->set_latency(0);
    }
    std::vector<sg4::Link*> uplinks;
    const auto leaf = [&](int d) { return static_cast<std::size_t>(d / n.leaf_size); };
    if (n.topology == NetworkTopology::fat_tree) {
      for (std::size_t l = 0; l <= leaf(p_.devices - 1); ++l) {
        uplinks.push_back(
            zone->create_split_duplex_link("uplink" + std::to_string(l), n.uplink_gbps * 1e9 / 8.0)->set_latency(0));
      }
    }
    using Dir = sg4::LinkInRoute::Direction;
    for (int i = 0; i < p_.devices; ++i) {
      for (int j = 0; j < p_.devices; ++j) {
        if (i == j) continue;
        std::vector<sg4::LinkInRoute> route{{node_links[static_cast<std::size_t>(i)], Dir::UP}};
        if (backbone != nullptr) route.emplace_back(backbone);
        if (!uplinks.empty() && leaf(i) != leaf(j)) {
          route.emplace_back(uplinks[leaf(i)], Dir::UP);
          route.emplace_back(uplinks[leaf(j)], Dir::DOWN);
        }
        route.emplace_back(node_links[static_cast<std::size_t>(j)], Dir::DOWN);
        zone->add_route(hosts_[static_cast<std::size_t>(i)]->get_netpoint(),
                        hosts_[static_cast<std::size_t>(j)]->get_netpoint(), nullptr, nullptr, route, false);
      }
    }
    if (p_.brick_upload) {
      storage_ = zone->create_host("storage", 1e9);
      auto* feed = zone->create_link("storage_link", 1e15)->set_latency(half_latency);
      for (int j = 0; j < p_.devices; ++j) {
        zone->add_route(storage_->get_netpoint(), hosts_[static_cast<std::size_t>(j)]->get_netpoint(), nullptr, nullptr,
                        {sg4::LinkInRoute(feed), {node_links[static_cast<std::size_t>(j)], Dir::DOWN}}, false);
      }
    }
    zone->seal();
  }

  static sg4::Mailbox* box(const char* kind, std::size_t i) {
    return sg4::Mailbox::by_name(std::string(kind) + std::to_string(i));
  }

  void send(sg4::Mailbox* to, std::int64_t bytes) {
    out_.bytes_moved += bytes;
    to->put_init(&token_, static_cast<std::uint64_t>(bytes))->detach();
  }

  // Waits for `count` messages on a mailbox, every receive posted at once (so that no sender waits for one).
  static void receive_all(sg4::Mailbox* from, std::int64_t count) {
    std::vector<sg4::CommPtr> comms;
    std::vector<int*> payloads(static_cast<std::size_t>(count));
    comms.reserve(payloads.size());
    for (int*& payload : payloads) comms.push_back(from->get_async(&payload));
    for (const sg4::CommPtr& comm : comms) comm->wait();
  }

  // Actors start in creation order at the frame's start, before time moves: receivers first, so that every receive
  // is posted before the first send.
  void spawn_frame() {
    const FramePlan& plan = *plan_;
    const std::int32_t devices = p_.devices;
    const std::int32_t parts = p_.compositors;
    devices_done_.clear();
    if (p_.image_transfer || p_.compositing) {
      for (std::int32_t k = 0; k < parts; ++k) {
        const auto node = static_cast<std::size_t>((p_.compositor + k) % devices);
        const std::int64_t images = p_.image_transfer ? static_cast<std::int64_t>(plan.jobs.size()) -
                                                            (plan.device_offset[node + 1] - plan.device_offset[node])
                                                      : 0;
        std::int64_t layer_pixels = 0;
        for (const FrameJob& j : plan.jobs) layer_pixels += direct_send_part(j.pixels, k, parts);
        const double blend_s =
            seconds(SimTime::from_ns_rounded(p_.ns_per_pixel_layer * static_cast<double>(layer_pixels)));
        sg4::SemaphorePtr done = sg4::Semaphore::create(0);
        devices_done_.push_back(done);
        sg4::Actor::create("compositor" + std::to_string(k), hosts_[node],
                           [this, node, images, blend_s, done, devices] {
                             receive_all(box("image", node), images);
                             if (!p_.compositing) return;
                             for (std::int32_t d = 0; d < devices; ++d) done->acquire();
                             sg4::this_actor::sleep_for(blend_s);
                           });
      }
    }
    if (p_.timing_broadcast) {
      for (std::size_t d = 0; d < hosts_.size(); ++d) {
        sg4::Actor::create("timing" + std::to_string(d), hosts_[d],
                           [d, devices] { receive_all(box("timing", d), devices - 1); });
      }
    }
    for (std::int32_t d = 0; d < devices; ++d) {
      sg4::Actor::create("device" + std::to_string(d), hosts_[static_cast<std::size_t>(d)], [this, d] { device(d); });
    }
    if (!plan.uploads.empty()) {
      sg4::Actor::create("storage", storage_, [this] {
        sg4::this_actor::sleep_for(seconds(p_.upload_constant));
        for (std::size_t u = 0; u < plan_->uploads.size(); ++u) send(box("upload", u), plan_->uploads[u].bytes);
      });
    }
  }

  void device(std::int32_t d) {
    const FramePlan& fp = *plan_;
    const auto dd = static_cast<std::size_t>(d);
    std::vector<int*> payloads(fp.uploads.size());
    std::vector<sg4::CommPtr> uploads(fp.uploads.size());  // this device's, received from the frame's start on
    for (std::size_t u = 0; u < fp.uploads.size(); ++u) {
      if (fp.uploads[u].device == d) uploads[u] = box("upload", u)->get_async(&payloads[u]);
    }
    sg4::this_actor::sleep_for(seconds(fp.start));
    for (std::int32_t j = fp.device_offset[dd]; j < fp.device_offset[dd + 1]; ++j) {
      const FrameJob& job = fp.jobs[static_cast<std::size_t>(j)];
      if (job.upload >= 0) {
        sg4::CommPtr& pending = uploads[static_cast<std::size_t>(job.upload)];
        if (pending) pending->wait();
        pending = nullptr;  // later jobs on the same brick do not wait again
      }
      sg4::this_actor::sleep_for(seconds(job.render));
      for (std::int32_t k = 0; p_.image_transfer && k < p_.compositors; ++k) {
        const std::int32_t node = (p_.compositor + k) % p_.devices;
        if (node != d) {
          send(box("image", static_cast<std::size_t>(node)),
               direct_send_part(job.pixels, k, p_.compositors) * p_.bytes_per_pixel);
        }
      }
    }
    if (p_.timing_broadcast) {
      const std::int64_t bytes = p_.bytes_per_job * (fp.device_offset[dd + 1] - fp.device_offset[dd]);
      for (std::int32_t k = 1; k < p_.devices; ++k) {
        send(box("timing", static_cast<std::size_t>((d + k) % p_.devices)), bytes);
      }
    }
    for (const sg4::SemaphorePtr& done : devices_done_) done->release();
  }

  std::unique_lock<std::mutex> lock_;
  EngineParams p_;
  std::unique_ptr<sg4::Engine> engine_;
  std::vector<sg4::Host*> hosts_;
  sg4::Host* storage_{nullptr};
  std::vector<sg4::SemaphorePtr> devices_done_;  // per compositor: released once by every device that finished
  FrameOutcome out_;
  const FramePlan* plan_{nullptr};
  double t0_{0};
  int token_{0};
};

}  // namespace

std::unique_ptr<FrameReplayer> make_simgrid_replayer(const EngineParams& engine, const NetworkParams& network) {
  return std::make_unique<SimGridReplayer>(engine, network);
}

}  // namespace brickyard
