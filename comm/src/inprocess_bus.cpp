#include "amr/comm/inprocess_bus.hpp"

#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "amr/comm/converters.hpp"

namespace amr::comm {

class InProcServerPort;
class InProcRobotPort;

struct InProcessBus::Impl {
  std::mutex mutex;
  std::deque<std::function<void()>> queue;
  InProcServerPort* server = nullptr;
  std::map<std::string, InProcRobotPort*> robots;
  std::set<std::string> watched;
  std::set<std::string> alive;
  std::optional<msg::Grid8> map;
  std::optional<msg::Grid8> prohibition;
  std::optional<msg::Grid16> lane;
  std::optional<msg::RegionList> regions;
  std::optional<msg::RegionStateList> region_state;

  void post(std::function<void()> f) { queue.push_back(std::move(f)); }  // mutex held
  void to_robots(const std::function<void(InProcRobotPort&)>& f);        // mutex held
  void liveliness(const std::string& robot_id, bool alive_now);          // mutex held
};

namespace {

template <class M, class Handler>
void deliver(const M& m, Topic topic, const Handler& handler,
             const std::function<void(const Rejection&)>& rejected) {
  auto v = from_msg(m);
  if (!v) {
    if (rejected) {
      rejected(Rejection{topic, v.error().message});
    }
    return;
  }
  if (handler) {
    handler(*v);
  }
}

}  // namespace

class InProcServerPort final : public ServerPort {
 public:
  explicit InProcServerPort(std::shared_ptr<InProcessBus::Impl> bus) : bus_(std::move(bus)) {}
  ~InProcServerPort() override;

  core::Status start(ServerHandlers handlers) override {
    std::lock_guard lock(bus_->mutex);
    handlers_ = std::move(handlers);
    started_ = true;
    return {};
  }
  core::Status watch_robot(const std::string& robot_id) override {
    if (!valid_robot_id(robot_id)) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              "invalid robot id \"" + robot_id + "\"");
    }
    std::lock_guard lock(bus_->mutex);
    if (bus_->watched.insert(robot_id).second && bus_->alive.contains(robot_id)) {
      bus_->liveliness(robot_id, true);
    }
    return {};
  }
  core::Status publish_map(const Grid8Sample& g) override {
    return latch(g, &InProcessBus::Impl::map, Topic::map);
  }
  core::Status publish_prohibition_mask(const Grid8Sample& g) override {
    return latch(g, &InProcessBus::Impl::prohibition, Topic::prohibition_mask);
  }
  core::Status publish_lane_mask(const Grid16Sample& g) override {
    return latch(g, &InProcessBus::Impl::lane, Topic::lane_mask);
  }
  core::Status publish_regions(const RegionsSample& r) override {
    return latch(r, &InProcessBus::Impl::regions, Topic::regions);
  }
  core::Status publish_multi_robot(const std::vector<FleetEntry>& fleet,
                                   std::int64_t stamp_ns) override;
  core::Status publish_robot_fleet(const std::string& robot_id,
                                   const std::vector<FleetEntry>& fleet,
                                   std::int64_t stamp_ns) override;
  core::Status publish_ticket_reply(const traffic::TicketReply& reply) override;
  core::Status publish_own_ticket_reply(const traffic::TicketReply& reply) override;
  core::Status publish_region_state(const std::vector<traffic::RegionStatus>& states,
                                    std::int64_t stamp_ns) override;

  /// Called with the bus mutex held; queues the delivery.
  void post_pose(const msg::RobotPose& m);
  void post_ticket(const msg::Ticket& m);
  void post_liveliness(const std::string& robot_id, bool alive);
  bool watching(const std::string& robot_id) const { return bus_->watched.contains(robot_id); }

 private:
  template <class S, class M>
  core::Status latch(const S& sample, std::optional<M> InProcessBus::Impl::*slot, Topic topic);

  std::shared_ptr<InProcessBus::Impl> bus_;
  ServerHandlers handlers_;
  bool started_ = false;
  friend struct InProcessBus::Impl;
};

class InProcRobotPort final : public RobotPort {
 public:
  InProcRobotPort(std::shared_ptr<InProcessBus::Impl> bus, std::string id)
      : bus_(std::move(bus)), robot_id_(std::move(id)) {}
  ~InProcRobotPort() override;

  core::Status start(RobotHandlers handlers) override {
    std::lock_guard lock(bus_->mutex);
    handlers_ = std::move(handlers);
    started_ = true;
    // Transient-local: the newest latched samples reach a late joiner at once.
    if (bus_->map)
      post(*bus_->map, Topic::map, &RobotHandlers::on_map);
    if (bus_->prohibition)
      post(*bus_->prohibition, Topic::prohibition_mask, &RobotHandlers::on_prohibition_mask);
    if (bus_->lane)
      post(*bus_->lane, Topic::lane_mask, &RobotHandlers::on_lane_mask);
    if (bus_->regions)
      post(*bus_->regions, Topic::regions, &RobotHandlers::on_regions);
    if (bus_->region_state)
      post(*bus_->region_state, Topic::region_state, &RobotHandlers::on_region_state);
    if (bus_->server != nullptr) {
      post_presence(true);
    }
    return {};
  }
  core::Status publish_pose(const RobotPoseSample& pose) override {
    if (pose.robot_id != robot_id_) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              "pose of \"" + pose.robot_id + "\" sent by " + robot_id_);
    }
    auto m = to_msg(pose);
    if (!m) {
      return m.error();
    }
    std::lock_guard lock(bus_->mutex);
    if (!bus_->alive.contains(robot_id_)) {
      bus_->alive.insert(robot_id_);
      bus_->liveliness(robot_id_, true);
    }
    if (bus_->server != nullptr) {
      bus_->server->post_pose(*m);
    }
    return {};
  }
  core::Status send_ticket(const traffic::Ticket& ticket) override {
    auto m = to_msg(ticket);
    if (!m) {
      return m.error();
    }
    std::lock_guard lock(bus_->mutex);
    if (bus_->server != nullptr) {
      bus_->server->post_ticket(*m);
    }
    return {};
  }
  const std::string& robot_id() const noexcept override { return robot_id_; }

  /// Mutex held. Queues `m` for this robot's `handler`.
  template <class M, class H>
  void post(const M& m, Topic topic, H RobotHandlers::*handler) {
    if (!started_) {
      return;
    }
    bus_->post([weak = std::weak_ptr<InProcessBus::Impl>(bus_), id = robot_id_, m, topic, handler] {
      // Queued work holds the bus weakly: undelivered messages never keep it alive.
      const auto bus = weak.lock();
      if (!bus) {
        return;
      }
      RobotHandlers h;
      {
        std::lock_guard lock(bus->mutex);
        const auto it = bus->robots.find(id);
        if (it == bus->robots.end()) {
          return;  // the port went away before delivery
        }
        h = it->second->handlers_;
      }
      deliver(m, topic, h.*handler, h.on_rejected);
    });
  }
  void post_presence(bool present) {
    if (!started_) {
      return;
    }
    bus_->post([weak = std::weak_ptr<InProcessBus::Impl>(bus_), id = robot_id_, present] {
      // Queued work holds the bus weakly: undelivered messages never keep it alive.
      const auto bus = weak.lock();
      if (!bus) {
        return;
      }
      std::function<void(bool)> f;
      {
        std::lock_guard lock(bus->mutex);
        const auto it = bus->robots.find(id);
        if (it == bus->robots.end()) {
          return;
        }
        f = it->second->handlers_.on_server_presence;
      }
      if (f) {
        f(present);
      }
    });
  }

 private:
  std::shared_ptr<InProcessBus::Impl> bus_;
  std::string robot_id_;
  RobotHandlers handlers_;
  bool started_ = false;
};

void InProcessBus::Impl::to_robots(const std::function<void(InProcRobotPort&)>& f) {
  for (auto& [id, port] : robots) {
    f(*port);
  }
}

void InProcessBus::Impl::liveliness(const std::string& robot_id, bool alive_now) {
  if (server != nullptr && watched.contains(robot_id)) {
    server->post_liveliness(robot_id, alive_now);
  }
}

template <class S, class M>
core::Status InProcServerPort::latch(const S& sample, std::optional<M> InProcessBus::Impl::*slot,
                                     Topic topic) {
  auto m = to_msg(sample);
  if (!m) {
    return m.error();
  }
  std::lock_guard lock(bus_->mutex);
  (*bus_).*slot = *m;
  bus_->to_robots([&](InProcRobotPort& r) {
    switch (topic) {
      case Topic::map:
        if constexpr (std::is_same_v<M, msg::Grid8>)
          r.post(*m, topic, &RobotHandlers::on_map);
        break;
      case Topic::prohibition_mask:
        if constexpr (std::is_same_v<M, msg::Grid8>)
          r.post(*m, topic, &RobotHandlers::on_prohibition_mask);
        break;
      case Topic::lane_mask:
        if constexpr (std::is_same_v<M, msg::Grid16>)
          r.post(*m, topic, &RobotHandlers::on_lane_mask);
        break;
      case Topic::regions:
        if constexpr (std::is_same_v<M, msg::RegionList>)
          r.post(*m, topic, &RobotHandlers::on_regions);
        break;
      default:
        break;
    }
  });
  return {};
}

core::Status InProcServerPort::publish_multi_robot(const std::vector<FleetEntry>& fleet,
                                                   std::int64_t stamp_ns) {
  auto m = to_msg(fleet, stamp_ns);
  if (!m) {
    return m.error();
  }
  std::lock_guard lock(bus_->mutex);
  bus_->to_robots(
      [&](InProcRobotPort& r) { r.post(*m, Topic::multi_robot, &RobotHandlers::on_multi_robot); });
  return {};
}

core::Status InProcServerPort::publish_robot_fleet(const std::string& robot_id,
                                                   const std::vector<FleetEntry>& fleet,
                                                   std::int64_t stamp_ns) {
  auto m = to_msg(fleet, stamp_ns);
  if (!m) {
    return m.error();
  }
  std::lock_guard lock(bus_->mutex);
  if (!watching(robot_id)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "no fleet topic for unwatched robot \"" + robot_id + "\"");
  }
  const auto it = bus_->robots.find(robot_id);
  if (it != bus_->robots.end()) {
    it->second->post(*m, Topic::fleet, &RobotHandlers::on_multi_robot);
  }
  return {};
}

core::Status InProcServerPort::publish_ticket_reply(const traffic::TicketReply& reply) {
  auto m = to_msg(reply);
  if (!m) {
    return m.error();
  }
  std::lock_guard lock(bus_->mutex);
  bus_->to_robots([&](InProcRobotPort& r) {
    r.post(*m, Topic::ticket_reply, &RobotHandlers::on_ticket_reply);
  });
  return {};
}

core::Status InProcServerPort::publish_own_ticket_reply(const traffic::TicketReply& reply) {
  auto m = to_msg(reply);
  if (!m) {
    return m.error();
  }
  std::lock_guard lock(bus_->mutex);
  const auto it = bus_->robots.find(reply.robot_id);
  if (!watching(reply.robot_id) || it == bus_->robots.end()) {
    return core::make_error(core::ErrorCode::state_error,
                            dds_name(Topic::own_ticket_reply, reply.robot_id) + ": no reader");
  }
  it->second->post(*m, Topic::own_ticket_reply, &RobotHandlers::on_ticket_reply);
  return {};
}

core::Status InProcServerPort::publish_region_state(
    const std::vector<traffic::RegionStatus>& states, std::int64_t stamp_ns) {
  auto m = to_msg(states, stamp_ns);
  if (!m) {
    return m.error();
  }
  std::lock_guard lock(bus_->mutex);
  bus_->region_state = *m;
  bus_->to_robots([&](InProcRobotPort& r) {
    r.post(*m, Topic::region_state, &RobotHandlers::on_region_state);
  });
  return {};
}

namespace {

/// Runs `f(handlers)` on the current server's handlers, if a server port still exists.
void with_server(const std::shared_ptr<InProcessBus::Impl>& bus,
                 const std::function<void(const ServerHandlers&)>& f,
                 ServerHandlers InProcServerPort::*member) {
  ServerHandlers h;
  {
    std::lock_guard lock(bus->mutex);
    if (bus->server == nullptr) {
      return;
    }
    h = (*bus->server).*member;
  }
  f(h);
}

}  // namespace

void InProcServerPort::post_pose(const msg::RobotPose& m) {
  if (!started_ || !watching(m.robot_id())) {
    return;
  }
  bus_->post([weak = std::weak_ptr<InProcessBus::Impl>(bus_), m] {
    // Queued work holds the bus weakly: undelivered messages never keep it alive.
    const auto bus = weak.lock();
    if (!bus) {
      return;
    }
    with_server(
        bus, [&](const ServerHandlers& h) { deliver(m, Topic::pose, h.on_pose, h.on_rejected); },
        &InProcServerPort::handlers_);
  });
}

void InProcServerPort::post_ticket(const msg::Ticket& m) {
  if (!started_) {
    return;
  }
  bus_->post([weak = std::weak_ptr<InProcessBus::Impl>(bus_), m] {
    // Queued work holds the bus weakly: undelivered messages never keep it alive.
    const auto bus = weak.lock();
    if (!bus) {
      return;
    }
    with_server(
        bus,
        [&](const ServerHandlers& h) { deliver(m, Topic::ticket, h.on_ticket, h.on_rejected); },
        &InProcServerPort::handlers_);
  });
}

void InProcServerPort::post_liveliness(const std::string& robot_id, bool alive) {
  if (!started_) {
    return;
  }
  bus_->post([weak = std::weak_ptr<InProcessBus::Impl>(bus_), robot_id, alive] {
    // Queued work holds the bus weakly: undelivered messages never keep it alive.
    const auto bus = weak.lock();
    if (!bus) {
      return;
    }
    with_server(
        bus,
        [&](const ServerHandlers& h) {
          if (h.on_robot_liveliness) {
            h.on_robot_liveliness(robot_id, alive);
          }
        },
        &InProcServerPort::handlers_);
  });
}

InProcServerPort::~InProcServerPort() {
  std::lock_guard lock(bus_->mutex);
  bus_->server = nullptr;
  bus_->watched.clear();
  // Latched samples die with their writer, as with DDS transient-local.
  bus_->map.reset();
  bus_->prohibition.reset();
  bus_->lane.reset();
  bus_->regions.reset();
  bus_->region_state.reset();
  bus_->to_robots([](InProcRobotPort& r) { r.post_presence(false); });
}

InProcRobotPort::~InProcRobotPort() {
  std::lock_guard lock(bus_->mutex);
  bus_->robots.erase(robot_id_);
  if (bus_->alive.erase(robot_id_) > 0) {
    bus_->liveliness(robot_id_, false);
  }
}

InProcessBus::InProcessBus() : impl_(std::make_shared<Impl>()) {}
InProcessBus::~InProcessBus() = default;

core::Result<std::unique_ptr<ServerPort>> InProcessBus::make_server_port() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->server != nullptr) {
    return core::make_error(core::ErrorCode::state_error, "a server port already exists");
  }
  auto port = std::make_unique<InProcServerPort>(impl_);
  impl_->server = port.get();
  impl_->to_robots([](InProcRobotPort& r) { r.post_presence(true); });
  return std::unique_ptr<ServerPort>(std::move(port));
}

core::Result<std::unique_ptr<RobotPort>> InProcessBus::make_robot_port(const std::string& id) {
  if (!valid_robot_id(id)) {
    return core::make_error(core::ErrorCode::invalid_argument, "invalid robot id \"" + id + "\"");
  }
  std::lock_guard lock(impl_->mutex);
  if (impl_->robots.contains(id)) {
    return core::make_error(core::ErrorCode::state_error, "robot port " + id + " exists");
  }
  auto port = std::make_unique<InProcRobotPort>(impl_, id);
  impl_->robots[id] = port.get();
  return std::unique_ptr<RobotPort>(std::move(port));
}

std::size_t InProcessBus::pump() {
  std::size_t delivered = 0;
  for (;;) {
    std::function<void()> next;
    {
      std::lock_guard lock(impl_->mutex);
      if (impl_->queue.empty()) {
        return delivered;
      }
      next = std::move(impl_->queue.front());
      impl_->queue.pop_front();
    }
    next();
    ++delivered;
  }
}

void InProcessBus::set_robot_alive(const std::string& robot_id, bool alive) {
  std::lock_guard lock(impl_->mutex);
  const bool was = impl_->alive.contains(robot_id);
  if (was == alive) {
    return;
  }
  if (alive) {
    impl_->alive.insert(robot_id);
  } else {
    impl_->alive.erase(robot_id);
  }
  impl_->liveliness(robot_id, alive);
}

}  // namespace amr::comm
