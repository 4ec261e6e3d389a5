#include "amr/comm/dds_ports.hpp"

#include <cstdio>
#include <map>
#include <mutex>

#include "amr/comm/converters.hpp"
#include "amr/comm/participant.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/traffic/ticket_identity.hpp"
#include "ros2_site_face.hpp"

namespace amr::comm {
namespace {

template <class M, class P>
using WriterPtr = std::unique_ptr<Writer<M, P>>;
template <class M, class P>
using ReaderPtr = std::unique_ptr<Reader<M, P>>;

using Grid8Writer = WriterPtr<msg::Grid8, msg::Grid8PubSubType>;
using Grid16Writer = WriterPtr<msg::Grid16, msg::Grid16PubSubType>;

core::Error write_failed(Topic topic) {
  return core::make_error(core::ErrorCode::io_error, "write on " + dds_name(topic) + " failed");
}

/// The per-robot topics are optimisations a site may switch on (relay_radius_m,
/// ticket_reply_per_robot): a keystore whose permissions predate one denies it, and the
/// robot is then served on the site-wide topic. Said once, with the fix.
/// Returns the endpoint, or null.
template <class T>
T optional_endpoint(core::Result<T>&& endpoint, const std::string& who, const char* fallback,
                    const char* setting) {
  if (endpoint) {
    return std::move(*endpoint);
  }
  std::fprintf(stderr,
               "amr comm: %s; %s %s (with DDS Security: permissions older than %s, regenerate "
               "them with amr keystore, docs/security.md)\n",
               endpoint.error().message.c_str(), who.c_str(), fallback, setting);
  return nullptr;
}

template <class W, class S>
core::Status convert_and_write(W& writer, const S& sample, Topic topic) {
  auto m = to_msg(sample);
  if (!m) {
    return m.error();
  }
  if (!writer->write(*m)) {
    return write_failed(topic);
  }
  return {};
}

/// Converts a received message and hands it on, or reports why it was dropped.
template <class M, class Handler>
auto accept(Topic topic, Handler* handler, std::function<void(const Rejection&)>* rejected) {
  return [topic, handler, rejected](M&& m, const SampleMeta&) {
    auto v = from_msg(m);
    if (!v) {
      if (*rejected) {
        (*rejected)(Rejection{topic, v.error().message});
      }
      return;
    }
    if (*handler) {
      (*handler)(*v);
    }
  };
}

template <class T>
core::Result<T> unwrap(core::Result<T>&& r, std::string_view what) {
  if (!r) {
    return core::make_error(r.error().code, std::string(what) + ": " + r.error().message);
  }
  return std::move(r);
}

class DdsServerPort final : public ServerPort {
 public:
  explicit DdsServerPort(bool own_ticket_replies) : own_ticket_replies_(own_ticket_replies) {}
  core::Status init(const config::CommConfig& config, const std::string& name) {
    auto p = Participant::create(config, name, std::string(kServerIdentity));
    if (!p) {
      return p.error();
    }
    participant_ = *p;
    if (auto s = make(map_, Topic::map); !s)
      return s;
    if (auto s = make(prohibition_, Topic::prohibition_mask); !s)
      return s;
    if (auto s = make(lane_, Topic::lane_mask); !s)
      return s;
    if (auto s = make(regions_, Topic::regions); !s)
      return s;
    if (auto s = make(multi_robot_, Topic::multi_robot); !s)
      return s;
    if (auto s = make(reply_, Topic::ticket_reply); !s)
      return s;
    if (auto s = make(state_, Topic::region_state); !s)
      return s;
    auto face = make_site_face(participant_, config);
    if (!face)
      return face.error();
    face_ = std::move(*face);
    return {};
  }

  core::Status start(ServerHandlers handlers) override {
    handlers_ = std::move(handlers);
    if (participant_->secure()) {
      participant_->on_identity([this](const RemoteIdentity& r) {
        if (handlers_.on_identity) {
          handlers_.on_identity(r);
        }
      });
      for (const auto& r : participant_->remote_identities()) {
        if (handlers_.on_identity) {
          handlers_.on_identity(r);  // those discovered before start()
        }
      }
    }
    auto plain = accept<msg::Ticket>(Topic::ticket, &handlers_.on_ticket, &handlers_.on_rejected);
    // Secure: a ticket counts only when its robot id is the CN of the writer's certificate.
    auto checked = [this](msg::Ticket&& m, const SampleMeta& meta) {
      auto v = from_msg(m);
      if (v) {
        const auto subject = participant_->authenticated_subject(meta.writer_participant);
        if (auto ok = traffic::check_ticket_identity(*v, subject.value_or("")); !ok) {
          v = ok.error();
        }
      }
      if (!v) {
        if (handlers_.on_rejected) {
          handlers_.on_rejected(Rejection{Topic::ticket, v.error().message});
        }
        return;
      }
      if (handlers_.on_ticket) {
        handlers_.on_ticket(*v);
      }
    };
    auto r = participant_->secure() ? Reader<msg::Ticket, msg::TicketPubSubType>::create(
                                          participant_, Topic::ticket, {}, checked)
                                    : Reader<msg::Ticket, msg::TicketPubSubType>::create(
                                          participant_, Topic::ticket, {}, plain);
    if (!r) {
      return r.error();
    }
    ticket_ = std::move(*r);
    return {};
  }

  core::Status watch_robot(const std::string& robot_id) override {
    if (!valid_robot_id(robot_id)) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              "invalid robot id \"" + robot_id + "\"");
    }
    std::lock_guard lock(mutex_);
    if (poses_.contains(robot_id)) {
      return {};
    }
    auto on_pose = [this, robot_id](msg::RobotPose&& m, const SampleMeta&) {
      auto v = from_msg(m);
      if (v && v->robot_id != robot_id) {
        v = core::make_error(core::ErrorCode::invalid_argument,
                             "pose of \"" + v->robot_id + "\" on the topic of " + robot_id);
      }
      if (!v) {
        if (handlers_.on_rejected) {
          handlers_.on_rejected(Rejection{Topic::pose, v.error().message});
        }
        return;
      }
      if (handlers_.on_pose) {
        handlers_.on_pose(*v);
      }
    };
    auto on_live = [this, robot_id](bool alive) {
      if (handlers_.on_robot_liveliness) {
        handlers_.on_robot_liveliness(robot_id, alive);
      }
    };
    // Liveliness is AUTOMATIC: the participant asserts it for all its writers, so a pose writer
    // deleted while its participant lives never lapses. Its unmatching does mark the robot.
    auto on_matched = [this, robot_id](int matched_writers) {
      if (matched_writers == 0 && handlers_.on_robot_liveliness) {
        handlers_.on_robot_liveliness(robot_id, false);
      }
    };
    auto r = Reader<msg::RobotPose, msg::RobotPosePubSubType>::create(
        participant_, Topic::pose, robot_id, on_pose, on_live, on_matched);
    if (!r) {
      return r.error();
    }
    poses_[robot_id] = std::move(*r);
    // The near list is an optimisation (relay_radius_m): a site whose DDS Security
    // permissions predate it still watches the robot and relays on /multi_robot.
    if (auto w = optional_endpoint(Writer<msg::MultiRobot, msg::MultiRobotPubSubType>::create(
                                       participant_, Topic::fleet, robot_id),
                                   robot_id, "gets the whole fleet on /multi_robot only",
                                   "relay_radius_m")) {
      fleets_[robot_id] = std::move(w);
    }
    if (!own_ticket_replies_) {
      return {};
    }
    if (auto w = optional_endpoint(Writer<msg::TicketReply, msg::TicketReplyPubSubType>::create(
                                       participant_, Topic::own_ticket_reply, robot_id),
                                   robot_id, "gets its ticket replies on /ticket_reply",
                                   "ticket_reply_per_robot")) {
      own_replies_[robot_id] = std::move(w);
    }
    return {};
  }

  core::Status publish_map(const Grid8Sample& g) override {
    return also_face(convert_and_write(map_, g, Topic::map), face_, &Ros2SiteFace::publish_map, g);
  }
  core::Status publish_prohibition_mask(const Grid8Sample& g) override {
    return also_face(convert_and_write(prohibition_, g, Topic::prohibition_mask), face_,
                     &Ros2SiteFace::publish_keepout_mask, g);
  }
  core::Status publish_lane_mask(const Grid16Sample& g) override {
    return also_face(convert_and_write(lane_, g, Topic::lane_mask), face_,
                     &Ros2SiteFace::publish_lane_mask, g);
  }
  core::Status publish_regions(const RegionsSample& r) override {
    return also_face(convert_and_write(regions_, r, Topic::regions), face_,
                     &Ros2SiteFace::publish_regions, r);
  }
  core::Status publish_multi_robot(const std::vector<FleetEntry>& fleet,
                                   std::int64_t stamp_ns) override {
    auto m = to_msg(fleet, stamp_ns);
    if (!m) {
      return m.error();
    }
    return multi_robot_->write(*m) ? core::Status{} : write_failed(Topic::multi_robot);
  }
  core::Status publish_robot_fleet(const std::string& robot_id,
                                   const std::vector<FleetEntry>& fleet,
                                   std::int64_t stamp_ns) override {
    auto m = to_msg(fleet, stamp_ns);
    if (!m) {
      return m.error();
    }
    std::lock_guard lock(mutex_);
    const auto it = fleets_.find(robot_id);
    if (it == fleets_.end()) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              "no fleet topic for unwatched robot \"" + robot_id + "\"");
    }
    return it->second->write(*m) ? core::Status{} : write_failed(Topic::fleet);
  }
  core::Status publish_ticket_reply(const traffic::TicketReply& reply) override {
    return convert_and_write(reply_, reply, Topic::ticket_reply);
  }
  core::Status publish_own_ticket_reply(const traffic::TicketReply& reply) override {
    std::lock_guard lock(mutex_);
    const auto it = own_replies_.find(reply.robot_id);
    if (it == own_replies_.end() || it->second->matched() == 0) {
      return core::make_error(core::ErrorCode::state_error,
                              dds_name(Topic::own_ticket_reply, reply.robot_id) +
                                  (it == own_replies_.end() ? ": no writer" : ": no reader yet"));
    }
    return convert_and_write(it->second, reply, Topic::own_ticket_reply);
  }
  core::Status publish_region_state(const std::vector<traffic::RegionStatus>& states,
                                    std::int64_t stamp_ns) override {
    auto m = to_msg(states, stamp_ns);
    if (!m) {
      return m.error();
    }
    return also_face(state_->write(*m) ? core::Status{} : write_failed(Topic::region_state), face_,
                     &Ros2SiteFace::publish_region_state, states);
  }

  ~DdsServerPort() override {
    participant_->on_identity({});
    // Readers first: their listeners use handlers_.
    ticket_.reset();
    std::lock_guard lock(mutex_);
    poses_.clear();
  }

 private:
  template <class W>
  core::Status make(W& writer, Topic topic) {
    using WriterT = typename W::element_type;
    auto w = WriterT::create(participant_, topic);
    if (!w) {
      return w.error();
    }
    writer = std::move(*w);
    return {};
  }

  std::shared_ptr<Participant> participant_;
  ServerHandlers handlers_;
  Grid8Writer map_;
  Grid8Writer prohibition_;
  Grid16Writer lane_;
  WriterPtr<msg::RegionList, msg::RegionListPubSubType> regions_;
  WriterPtr<msg::MultiRobot, msg::MultiRobotPubSubType> multi_robot_;
  WriterPtr<msg::TicketReply, msg::TicketReplyPubSubType> reply_;
  WriterPtr<msg::RegionStateList, msg::RegionStateListPubSubType> state_;
  ReaderPtr<msg::Ticket, msg::TicketPubSubType> ticket_;
  std::mutex mutex_;
  std::map<std::string, ReaderPtr<msg::RobotPose, msg::RobotPosePubSubType>> poses_;
  std::map<std::string, WriterPtr<msg::MultiRobot, msg::MultiRobotPubSubType>> fleets_;
  const bool own_ticket_replies_;  ///< ticket_reply_per_robot: watched robots get own_replies_
  std::map<std::string, WriterPtr<msg::TicketReply, msg::TicketReplyPubSubType>> own_replies_;
  std::unique_ptr<Ros2SiteFace> face_;  ///< comm.ros2 on: the site's ROS 2 topics
};

class DdsRobotPort final : public RobotPort {
 public:
  /// `observer`: the site port's reader set (no writers, no per-robot or reply readers).
  explicit DdsRobotPort(std::string robot_id, bool observer = false)
      : robot_id_(std::move(robot_id)), observer_(observer) {}

  core::Status init(const config::CommConfig& config) {
    auto p = Participant::create(config, robot_id_);
    if (!p) {
      return p.error();
    }
    participant_ = *p;
    if (observer_) {
      return {};
    }
    auto pose = Writer<msg::RobotPose, msg::RobotPosePubSubType>::create(participant_, Topic::pose,
                                                                         robot_id_);
    if (!pose) {
      return pose.error();
    }
    pose_ = std::move(*pose);
    auto ticket = Writer<msg::Ticket, msg::TicketPubSubType>::create(participant_, Topic::ticket);
    if (!ticket) {
      return ticket.error();
    }
    ticket_ = std::move(*ticket);
    return {};
  }

  core::Status start(RobotHandlers handlers) override {
    h_ = std::move(handlers);
    auto* rej = &h_.on_rejected;
    auto map = Reader<msg::Grid8, msg::Grid8PubSubType>::create(
        participant_, Topic::map, {}, accept<msg::Grid8>(Topic::map, &h_.on_map, rej));
    auto pro = Reader<msg::Grid8, msg::Grid8PubSubType>::create(
        participant_, Topic::prohibition_mask, {},
        accept<msg::Grid8>(Topic::prohibition_mask, &h_.on_prohibition_mask, rej));
    auto lane = Reader<msg::Grid16, msg::Grid16PubSubType>::create(
        participant_, Topic::lane_mask, {},
        accept<msg::Grid16>(Topic::lane_mask, &h_.on_lane_mask, rej));
    auto regions = Reader<msg::RegionList, msg::RegionListPubSubType>::create(
        participant_, Topic::regions, {},
        accept<msg::RegionList>(Topic::regions, &h_.on_regions, rej));
    auto fleet = Reader<msg::MultiRobot, msg::MultiRobotPubSubType>::create(
        participant_, Topic::multi_robot, {},
        accept<msg::MultiRobot>(Topic::multi_robot, &h_.on_multi_robot, rej));
    auto presence = [this](int matched) {
      const bool present = matched > 0;
      if (present != server_present_.exchange(present) && h_.on_server_presence) {
        h_.on_server_presence(present);
      }
    };
    auto state = Reader<msg::RegionStateList, msg::RegionStateListPubSubType>::create(
        participant_, Topic::region_state, {},
        accept<msg::RegionStateList>(Topic::region_state, &h_.on_region_state, rej), {}, presence);
    for (const core::Error* e :
         {map ? nullptr : &map.error(), pro ? nullptr : &pro.error(),
          lane ? nullptr : &lane.error(), regions ? nullptr : &regions.error(),
          fleet ? nullptr : &fleet.error(), state ? nullptr : &state.error()}) {
      if (e != nullptr) {
        return *e;
      }
    }
    map_ = std::move(*map);
    prohibition_ = std::move(*pro);
    lane_ = std::move(*lane);
    regions_ = std::move(*regions);
    fleet_ = std::move(*fleet);
    state_ = std::move(*state);
    if (observer_) {
      return {};
    }
    auto near = Reader<msg::MultiRobot, msg::MultiRobotPubSubType>::create(
        participant_, Topic::fleet, robot_id_,
        accept<msg::MultiRobot>(Topic::fleet, &h_.on_multi_robot, rej));
    auto reply = Reader<msg::TicketReply, msg::TicketReplyPubSubType>::create(
        participant_, Topic::ticket_reply, {},
        accept<msg::TicketReply>(Topic::ticket_reply, &h_.on_ticket_reply, rej));
    auto own_reply = Reader<msg::TicketReply, msg::TicketReplyPubSubType>::create(
        participant_, Topic::own_ticket_reply, robot_id_,
        accept<msg::TicketReply>(Topic::own_ticket_reply, &h_.on_ticket_reply, rej));
    if (!reply) {
      return reply.error();
    }
    // Optional like the server's writers: without them the robot is served site-wide.
    near_ = optional_endpoint(std::move(near), robot_id_, "hears the fleet on /multi_robot only",
                              "relay_radius_m");
    own_reply_ = optional_endpoint(std::move(own_reply), robot_id_,
                                   "reads its ticket replies on /ticket_reply only",
                                   "ticket_reply_per_robot");
    reply_ = std::move(*reply);
    return {};
  }

  core::Status publish_pose(const RobotPoseSample& pose) override {
    if (observer_ || pose.robot_id != robot_id_) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              "pose of \"" + pose.robot_id + "\" sent by " + robot_id_);
    }
    return convert_and_write(pose_, pose, Topic::pose);
  }
  core::Status send_ticket(const traffic::Ticket& ticket) override {
    if (observer_) {
      return core::make_error(core::ErrorCode::invalid_argument, robot_id_ + " only observes");
    }
    return convert_and_write(ticket_, ticket, Topic::ticket);
  }
  const std::string& robot_id() const noexcept override { return robot_id_; }

  ~DdsRobotPort() override {
    map_.reset();
    prohibition_.reset();
    lane_.reset();
    regions_.reset();
    fleet_.reset();
    near_.reset();
    own_reply_.reset();
    reply_.reset();
    state_.reset();
  }

 private:
  std::string robot_id_;
  bool observer_ = false;
  std::shared_ptr<Participant> participant_;
  RobotHandlers h_;
  std::atomic<bool> server_present_{false};
  WriterPtr<msg::RobotPose, msg::RobotPosePubSubType> pose_;
  WriterPtr<msg::Ticket, msg::TicketPubSubType> ticket_;
  ReaderPtr<msg::Grid8, msg::Grid8PubSubType> map_;
  ReaderPtr<msg::Grid8, msg::Grid8PubSubType> prohibition_;
  ReaderPtr<msg::Grid16, msg::Grid16PubSubType> lane_;
  ReaderPtr<msg::RegionList, msg::RegionListPubSubType> regions_;
  ReaderPtr<msg::MultiRobot, msg::MultiRobotPubSubType> fleet_;
  ReaderPtr<msg::MultiRobot, msg::MultiRobotPubSubType> near_;  ///< /<robot>/fleet (relay_radius_m)
  ReaderPtr<msg::TicketReply, msg::TicketReplyPubSubType> reply_;
  ReaderPtr<msg::TicketReply, msg::TicketReplyPubSubType> own_reply_;  ///< /<robot>/ticket_reply
  ReaderPtr<msg::RegionStateList, msg::RegionStateListPubSubType> state_;
};

class DdsSitePort final : public SitePort {
 public:
  explicit DdsSitePort(const std::string& name) : port_(name, /*observer=*/true) {}
  core::Status init(const config::CommConfig& config) { return port_.init(config); }
  core::Status start(RobotHandlers handlers) override { return port_.start(std::move(handlers)); }

 private:
  DdsRobotPort port_;
};

}  // namespace

core::Result<std::unique_ptr<ServerPort>> make_dds_server_port(const config::CommConfig& config,
                                                               const std::string& name,
                                                               bool own_ticket_replies) {
  auto port = std::make_unique<DdsServerPort>(own_ticket_replies);
  if (auto s = port->init(config, name); !s) {
    return s.error();
  }
  return std::unique_ptr<ServerPort>(std::move(port));
}

core::Result<std::unique_ptr<RobotPort>> make_dds_robot_port(const config::CommConfig& config,
                                                             const std::string& robot_id) {
  if (!valid_robot_id(robot_id)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "invalid robot id \"" + robot_id + "\"");
  }
  auto port = std::make_unique<DdsRobotPort>(robot_id);
  if (auto s = port->init(config); !s) {
    return s.error();
  }
  return std::unique_ptr<RobotPort>(std::move(port));
}

core::Result<std::unique_ptr<SitePort>> make_dds_site_port(const config::CommConfig& config,
                                                           const std::string& name) {
  auto port = std::make_unique<DdsSitePort>(name);
  if (auto s = port->init(config); !s) {
    return s.error();
  }
  return std::unique_ptr<SitePort>(std::move(port));
}

}  // namespace amr::comm
