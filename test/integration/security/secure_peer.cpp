// A robot-side process for the security tests (real Fast DDS, local profile).
//   secure_peer --domain D --id ID [--keystore DIR] --mode listen|reserve|forge
//               [--region R] [--victim V]
// With --keystore the participant uses DDS Security with identity ID from DIR; without, it is a
// plain participant (no certificate at all).
// listen:  prints what arrives: "regions N", "grid map V WxH", "state R holder=H",
//          "reply ROBOT R STATUS".
// reserve: also asks for region R as itself until granted ("granted R"), parks at its centre.
// forge:   as ID, tries to act as V: a writer on V's pose topic ("pose writer refused" /
//          "pose writer created"), poses carrying V's id on its own topic, and tickets in V's
//          name releasing and reserving R ("forged tickets sent"); then a ticket of its own for R
//          ("own ticket sent").
// Prints "participant refused: ..." and exits 3 when the participant cannot be created.
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/participant.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"

namespace {

std::mutex g_out;
void say(const std::string& line) {
  std::lock_guard lock(g_out);
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

std::int64_t now_ns() {
  return std::chrono::system_clock::now().time_since_epoch().count();
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> opt;
  for (int i = 1; i + 1 < argc; i += 2) {
    opt[std::string(argv[i]).substr(2)] = argv[i + 1];
  }
  amr::config::CommConfig comm;
  comm.domain_id = std::stoi(opt["domain"]);
  if (opt.count("keystore") != 0) {
    comm.secure = true;
    comm.keystore = opt["keystore"];
  }
  const std::string id = opt["id"];
  const std::string mode = opt.count("mode") != 0 ? opt["mode"] : "listen";
  const std::string region = opt["region"];
  const std::string victim = opt["victim"];

  auto port_result = amr::comm::make_dds_robot_port(comm, id);
  if (!port_result) {
    say("participant refused: " + port_result.error().message);
    return 3;
  }
  auto& port = **port_result;
  std::atomic<bool> granted{false};
  amr::comm::RobotHandlers h;
  h.on_map = [](const amr::comm::Grid8Sample& g) {
    say("grid map " + std::to_string(g.version) + " " + std::to_string(g.grid.width()) + "x" +
        std::to_string(g.grid.height()));
  };
  h.on_regions = [](const amr::comm::RegionsSample& r) {
    say("regions " + std::to_string(r.regions.size()));
  };
  h.on_region_state = [](const std::vector<amr::traffic::RegionStatus>& states) {
    for (const auto& s : states) {
      say("state " + s.region_id + " holder=" + (s.holder.empty() ? "-" : s.holder));
    }
  };
  h.on_ticket_reply = [&](const amr::traffic::TicketReply& r) {
    say("reply " + r.robot_id + " " + (r.region_ids.empty() ? "-" : r.region_ids[0]) + " " +
        std::string(amr::traffic::to_string(r.status)));
    if (r.robot_id == id && r.status == amr::traffic::ReplyStatus::granted) {
      granted = true;
    }
  };
  if (auto s = port.start(h); !s) {
    say("participant refused: " + s.error().message);
    return 3;
  }
  say("started");

  const auto session = static_cast<std::uint64_t>(now_ns());
  std::uint64_t seq = 0;
  auto ticket = [&](const std::string& robot, amr::traffic::TicketAction action) {
    amr::traffic::Ticket t;
    t.robot_id = robot;
    t.region_ids = {region};
    t.action = action;
    t.session = session;
    t.seq = ++seq;
    t.priority = 9;
    (void)port.send_ticket(t);
  };
  const amr::core::Pose2 parked{5.0, 0.0, 0.0};
  bool said_granted = false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int round = 0;
  std::unique_ptr<amr::comm::Writer<amr::msg::RobotPose, amr::msg::RobotPosePubSubType>> own_topic;
  while (std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ++round;
    if (mode == "reserve") {
      (void)port.publish_pose({id, parked, {0.0, 0.0}, 0.3, now_ns()});
      if (!granted && round % 10 == 1) {
        ticket(id, amr::traffic::TicketAction::reserve);
      }
      if (granted && !said_granted) {
        said_granted = true;
        say("granted " + region);
      }
    } else if (mode == "forge" && round == 10) {
      // 1. Publish on the victim's pose topic: DDS access control refuses the writer locally.
      auto p = amr::comm::Participant::create(comm, id + "_forger", id);
      if (p) {
        auto own = amr::comm::Writer<amr::msg::RobotPose, amr::msg::RobotPosePubSubType>::create(
            *p, amr::comm::Topic::pose, id);
        if (own) {
          own_topic = std::move(*own);
        }
        auto w = amr::comm::Writer<amr::msg::RobotPose, amr::msg::RobotPosePubSubType>::create(
            *p, amr::comm::Topic::pose, victim);
        say(w ? "pose writer created" : "pose writer refused");
        if (w) {
          amr::msg::RobotPose m;
          m.robot_id(victim);
          m.radius_m(0.3);
          m.stamp_ns(static_cast<std::uint64_t>(now_ns()));
          (void)(*w)->write(m);
        }
      } else {
        say("pose writer refused");
      }
      // 3. Tickets in the victim's name on the shared /ticket topic.
      ticket(victim, amr::traffic::TicketAction::release);
      ticket(victim, amr::traffic::TicketAction::reserve);
      say("forged tickets sent");
    } else if (mode == "forge" && round == 20) {
      ticket(id, amr::traffic::TicketAction::reserve);
      say("own ticket sent");
    }
    if (mode == "forge" && round >= 10) {
      (void)port.publish_pose({id, {1.0, 0.0, 0.0}, {0.0, 0.0}, 0.3, now_ns()});
      // 2. The victim's id on its own pose topic (once the server listens to it): our port
      //    refuses that locally, so through a writer of its own; the server must reject it.
      if (round > 20 && own_topic) {
        amr::msg::RobotPose m;
        m.robot_id(victim);
        m.x_m(9.0);
        m.radius_m(0.3);
        m.stamp_ns(static_cast<std::uint64_t>(now_ns()));
        (void)own_topic->write(m);
      }
    }
  }
  return 0;
}
