// libFuzzer target: raw serialized payloads, as a foreign or broken DDS writer can put them on
// the wire, through each topic's deserializer (GuardedType, the one place every reader of the
// project decodes with) and on into what the reader does with the message: the converters,
// the traffic server node (tickets, poses), the robot's region client (replies, region state,
// regions), amrd's goal / scan checks, the operator's status check, the plan (a ROS 2
// nav_msgs/Path) as the operator port converts and checks it, and what amrd's ROS 2 face reads
// (comm.ros2: sensor_msgs/LaserScan, goal_pose, initialpose, /tf_static) through its converters.
//
// Input: byte 0 picks the topic, byte 1 how the payload is made from the rest:
//   0: the rest as it is (random bytes);
//   1: a valid sample of the topic, truncated to a length taken from the rest;
//   2: a valid sample behind a foreign encapsulation header (XCDR2 `00 07`, PL_CDR2, ...);
//   3: a valid sample with 4-byte words overwritten (huge lengths, bad enum values, ...).
// Asserted (abort = finding): deserialize() never throws and never crashes (ASan + UBSan);
// it reports every refusal with a reason in thread_decode_context(), counts it exactly once
// and writes nothing then; a truncated sample or an unknown encapsulation is refused; what it
// accepts re-serializes and decodes to the same message; a refused or rejected sample leaves
// the server unchanged.
// Built and run for a fixed number of inputs by run_fuzz.sh (clang, libFuzzer).
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amr/comm/converters.hpp"
#include "amr/comm/guarded_type.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/msg/ros2_msgsPubSubTypes.h"
#include "amr/traffic/region_client.hpp"
#include "plan_wire.hpp"
#include "ros2_robot_convert.hpp"
#include "ros2_wire.hpp"
#include "server_node.hpp"

namespace {

using namespace amr;
using eprosima::fastrtps::rtps::SerializedPayload_t;

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what.c_str());
  std::abort();
}

void expect(bool ok, const std::string& what) {
  if (!ok) {
    finding(what);
  }
}

/// The server side of the node, with its handlers handed to the fuzzer.
class CapturePort final : public comm::ServerPort {
 public:
  core::Status start(comm::ServerHandlers handlers) override {
    handlers_ = std::move(handlers);
    return {};
  }
  core::Status watch_robot(const std::string&) override { return {}; }
  core::Status publish_map(const comm::Grid8Sample&) override { return {}; }
  core::Status publish_prohibition_mask(const comm::Grid8Sample&) override { return {}; }
  core::Status publish_lane_mask(const comm::Grid16Sample&) override { return {}; }
  core::Status publish_regions(const comm::RegionsSample&) override { return {}; }
  core::Status publish_multi_robot(const std::vector<comm::FleetEntry>&, std::int64_t) override {
    return {};
  }
  core::Status publish_robot_fleet(const std::string&, const std::vector<comm::FleetEntry>&,
                                   std::int64_t) override {
    return {};
  }
  core::Status publish_ticket_reply(const traffic::TicketReply& reply) override {
    auto m = comm::to_msg(reply);
    expect(m.ok() && comm::from_msg(*m).ok(), "server sends a reply the converters refuse");
    return {};
  }
  core::Status publish_own_ticket_reply(const traffic::TicketReply& reply) override {
    return publish_ticket_reply(reply);
  }

  core::Status publish_region_state(const std::vector<traffic::RegionStatus>& states,
                                    std::int64_t stamp_ns) override {
    expect(comm::to_msg(states, stamp_ns).ok(), "server sends a region state it cannot convert");
    return {};
  }
  comm::ServerHandlers handlers_;
};

core::Region region(const std::string& id, std::vector<core::Vec2> pts, double margin) {
  return {id, std::move(core::ConvexPolygon::from_points(pts).value()), margin, {}};
}

std::vector<core::Region> site_regions() {
  return {region("narrow", {{4, -1}, {6, -1}, {6, 1}, {4, 1}}, 0.5),
          region("dock", {{10, 0}, {12, 0}, {12, 2}}, 0.3)};
}

/// One server node and one region client, made once: the inputs go on against one process
/// that has already seen many samples, as a long-running reader does.
struct Rig {
  Rig() {
    config.regions = "code:regions";
    config.robots = {"amr_a"};
    sources.regions = [](const std::filesystem::path&) -> core::Result<std::vector<core::Region>> {
      return site_regions();
    };
    node = std::make_unique<tools::TrafficServerNode>(config, sources, port, clock);
    if (!node->start().ok()) {
      finding("server node did not start");
    }
    client = std::make_unique<traffic::RegionClient>(
        traffic::RegionClientConfig{"amr_a", 1, core::from_seconds(1.0)}, site_regions(), 7);
  }
  traffic::TrafficConfig config;
  traffic::MapSources sources;
  core::SimClock clock;
  CapturePort port;
  std::unique_ptr<tools::TrafficServerNode> node;
  std::unique_ptr<traffic::RegionClient> client;
};

Rig& rig() {
  static Rig r;
  return r;
}

// ------------------------------------------------------------------ valid samples to damage

msg::Ticket valid_ticket() {
  msg::Ticket m;
  m.robot_id("amr_b");
  m.region_ids({"narrow", "dock"});
  m.action(msg::TICKET_RESERVE);
  m.session(3);
  m.seq(9);
  m.priority(2);
  m.server_epoch(rig().node->epoch());
  return m;
}
msg::RobotPose valid_pose() {
  msg::RobotPose m;
  m.robot_id("amr_a");
  m.stamp_ns(1000);
  m.x_m(5.0);
  m.yaw_rad(0.5);
  m.radius_m(0.3);
  return m;
}
msg::Grid8 valid_grid8() {
  msg::Grid8 m;
  m.frame_id("map");
  m.geometry().width(4);
  m.geometry().height(2);
  m.geometry().resolution_m(0.05);
  m.data({0, 1, 2, 3, 254, 255, 0, 7});
  return m;
}
msg::Grid16 valid_grid16() {
  msg::Grid16 m;
  m.frame_id("map");
  m.geometry().width(2);
  m.geometry().height(2);
  m.geometry().resolution_m(0.1);
  m.data({0, 9000, 35999, 65535});
  return m;
}
msg::RegionList valid_regions() {
  msg::RegionList m;
  msg::RegionDef d;
  d.id("narrow");
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{4, -1}, {6, -1}, {6, 1}}) {
    msg::Point2 p;
    p.x_m(x);
    p.y_m(y);
    d.vertices().push_back(p);
  }
  d.margin_m(0.5);
  m.regions().push_back(d);
  return m;
}
msg::MultiRobot valid_fleet() {
  msg::MultiRobot m;
  msg::FleetEntry e;
  e.pose(valid_pose());
  e.alive(true);
  m.robots().push_back(e);
  return m;
}
msg::TicketReply valid_reply() {
  msg::TicketReply m;
  m.robot_id("amr_a");
  m.region_ids({"narrow"});
  m.session(7);
  m.seq(1);
  m.status(msg::REPLY_GRANTED);
  m.reason("none");
  return m;
}
msg::RegionStateList valid_state() {
  msg::RegionStateList m;
  msg::RegionState s;
  s.region_id("narrow");
  s.holder("amr_b");
  s.queue({"amr_a"});
  m.regions().push_back(s);
  return m;
}
msg::Goal valid_goal() {
  msg::Goal m;
  m.robot_id("amr_a");
  m.seq(4);
  m.x_m(1.0);
  m.y_m(2.0);
  return m;
}
msg::LaserScan valid_scan() {
  msg::LaserScan m;
  m.angle_min_rad(-1.0F);
  m.angle_increment_rad(0.5F);
  m.range_min_m(0.1F);
  m.range_max_m(10.0F);
  m.ranges_m({1.0F, 2.0F, 3.0F, 4.0F, 5.0F});
  return m;
}
msg::RobotStatus valid_status() {
  msg::RobotStatus m;
  m.robot_id("amr_a");
  m.state("idle");
  m.safety("ready");
  m.stop_reason("none");
  return m;
}

nav_msgs::msg::dds_::Path_ valid_plan() {
  comm::PlanSample p;
  p.robot_id = "amr_a";
  p.stamp_ns = 1'766'000'000'000'000'000;
  p.poses = {{1.0, 2.0, 0.0}, {1.5, 2.0, 0.5}, {2.0, 2.5, 1.0}};
  return comm::to_ros_path(p);
}

// The ROS 2 face's inputs, as rviz2 and a ROS 2 lidar driver send them.
sensor_msgs::msg::dds_::LaserScan_ valid_ros_scan() {
  sensor_msgs::msg::dds_::LaserScan_ m;
  m.header().frame_id("amr_a/laser");
  m.angle_min(-1.0F);
  m.angle_max(1.0F);
  m.angle_increment(0.5F);
  m.range_min(0.1F);
  m.range_max(10.0F);
  m.ranges({1.0F, 2.0F, 3.0F, 4.0F, 5.0F});
  return m;
}
geometry_msgs::msg::dds_::PoseStamped_ valid_goal_pose() {
  geometry_msgs::msg::dds_::PoseStamped_ m;
  m.header().frame_id("map");
  m.pose(comm::ros_pose({2.0, 1.0, 0.5}));
  return m;
}
geometry_msgs::msg::dds_::PoseWithCovarianceStamped_ valid_initial_pose() {
  geometry_msgs::msg::dds_::PoseWithCovarianceStamped_ m;
  m.header().frame_id("map");
  m.pose().pose(comm::ros_pose({1.0, 1.5, 0.0}));
  m.pose().covariance()[0] = 0.25;
  m.pose().covariance()[7] = 0.25;
  m.pose().covariance()[35] = 0.07;
  return m;
}
tf2_msgs::msg::dds_::TFMessage_ valid_tf_static() {
  tf2_msgs::msg::dds_::TFMessage_ m;
  geometry_msgs::msg::dds_::TransformStamped_ t;
  t.header().frame_id("amr_a/base_link");
  t.child_frame_id("amr_a/laser");
  t.transform().translation().x(0.1);
  t.transform().rotation().w(1.0);
  m.transforms().push_back(t);
  return m;
}

template <class PubSubT>
std::vector<std::uint8_t> serialize(typename PubSubT::type msg) {
  PubSubT type;
  SerializedPayload_t p(type.getSerializedSizeProvider(&msg)());
  expect(type.serialize(&msg, &p), "a valid sample does not serialize");
  return {p.data, p.data + p.length};
}

// --------------------------------------------------------------------- payload construction

/// Values that break lengths and enums when written over a field.
std::uint32_t hostile_word(FuzzedDataProvider& in) {
  static const std::uint32_t kWords[] = {0xFFFFFFFFU, 0x7FFFFFFFU, 0x80000000U, 0x00010000U,
                                         0x01000000U, 2U,          4U,          0U};
  return in.ConsumeBool() ? kWords[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kWords) - 1)]
                          : in.ConsumeIntegral<std::uint32_t>();
}

struct Payload {
  std::vector<std::uint8_t> bytes;
  bool must_fail = false;  ///< truncated or foreign encapsulation: no decoder may accept it
  std::string made;        ///< for the finding's message
};

Payload make_payload(std::vector<std::uint8_t> valid, int mode, FuzzedDataProvider& in) {
  Payload p;
  switch (mode) {
    case 0:
      p.bytes = in.ConsumeRemainingBytes<std::uint8_t>();
      p.made = "random";
      break;
    case 1: {
      const auto keep = in.ConsumeIntegralInRange<std::size_t>(0, valid.size() - 1);
      valid.resize(keep);
      p.bytes = std::move(valid);
      p.must_fail = true;
      p.made = "truncated to " + std::to_string(keep);
      break;
    }
    case 2: {
      // Accepted by Fast CDR 1.x: 00 00 / 00 01 (CDR BE / LE) and 00 02 / 00 03 (PL_CDR).
      static const std::uint8_t kForeign[][2] = {{0x00, 0x06}, {0x00, 0x07}, {0x00, 0x08},
                                                 {0x00, 0x09}, {0x00, 0x0a}, {0x00, 0x0b},
                                                 {0x01, 0x01}, {0xff, 0xff}};
      const auto& h = kForeign[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kForeign) - 1)];
      valid[0] = h[0];
      valid[1] = h[1];
      p.bytes = std::move(valid);
      p.must_fail = true;
      p.made = "encapsulation " + std::to_string(h[0]) + " " + std::to_string(h[1]);
      break;
    }
    default: {
      const int n = in.ConsumeIntegralInRange(1, 4);
      for (int i = 0; i < n && valid.size() > 8; ++i) {
        const auto at = 4 + 4 * in.ConsumeIntegralInRange<std::size_t>(0, (valid.size() - 8) / 4);
        const std::uint32_t w = hostile_word(in);
        std::memcpy(valid.data() + at, &w, sizeof w);
      }
      p.bytes = std::move(valid);
      p.made = "words overwritten";
      break;
    }
  }
  return p;
}

// ------------------------------------------------------------------------ decode and handle

struct ServerState {
  std::vector<traffic::RegionStatus> regions;
  std::uint64_t arbiter_version;
  bool operator==(const ServerState&) const = default;
};
ServerState server_state() {
  return {rig().node->arbiter().region_states(), rig().node->arbiter().version()};
}

/// The fuzzer's own counter per topic, as a Reader has one.
comm::ReaderHealth* health(const char* topic) {
  static std::map<std::string, std::shared_ptr<comm::ReaderHealth>> all;
  auto& h = all[topic];
  if (!h) {
    h = comm::reader_health(std::string("fuzz/") + topic, "fuzz_raw_payloads");
  }
  return h.get();
}

/// Decodes as every reader does; returns the message when GuardedType accepted it.
template <class PubSubT>
std::optional<typename PubSubT::type> decode(const Payload& p, const char* topic) {
  using Msg = typename PubSubT::type;
  comm::GuardedType<PubSubT> type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(p.bytes.size()));
  if (!p.bytes.empty()) {
    std::memcpy(payload.data, p.bytes.data(), p.bytes.size());
  }
  payload.length = static_cast<std::uint32_t>(p.bytes.size());
  Msg sentinel;  // what the output must still be after a refusal
  Msg out = sentinel;
  comm::DecodeContext& ctx = comm::thread_decode_context();
  ctx.health = health(topic);
  ctx.last_ok = true;
  ctx.last_reason.clear();
  const auto counted = ctx.health->malformed();
  const bool ok = type.deserialize(&payload, &out);  // an escaping exception is a finding
  ctx.health = nullptr;
  expect(ok == ctx.last_ok, std::string(topic) + ": result and decode context disagree");
  expect(health(topic)->malformed() - counted == (ok ? 0U : 1U),
         std::string(topic) + ": a refusal not counted exactly once");
  if (!ok) {
    expect(!ctx.last_reason.empty(), std::string(topic) + ": refused without a reason");
    expect(out == sentinel, std::string(topic) + ": a refused sample wrote its output");
    return std::nullopt;
  }
  expect(!p.must_fail, std::string(topic) + ": accepted a payload that must fail (" + p.made + ")");
  // What was accepted is a message: it serializes and decodes again, and from then on
  // round-trips byte for byte (bytes, not operator==: a NaN is not equal to itself; the first
  // pass may drop what CDR strings cannot carry: a string is written up to its first NUL).
  auto encode = [&](Msg& m) {
    PubSubT plain;
    SerializedPayload_t p(plain.getSerializedSizeProvider(&m)());
    expect(plain.serialize(&m, &p), std::string(topic) + ": accepted sample does not serialize");
    return std::vector<std::uint8_t>(p.data, p.data + p.length);
  };
  auto redecode = [&](const std::vector<std::uint8_t>& bytes) {
    SerializedPayload_t p(static_cast<std::uint32_t>(bytes.size()));
    std::memcpy(p.data, bytes.data(), bytes.size());
    p.length = static_cast<std::uint32_t>(bytes.size());
    Msg back;
    expect(type.deserialize(&p, &back), std::string(topic) +
                                            ": re-serialized sample does not "
                                            "decode");
    return back;
  };
  const auto first = encode(out);
  Msg once = redecode(first);
  expect(encode(once) == first, std::string(topic) + ": accepted sample does not round-trip");
  return out;
}

template <class Msg, class Handler>
void to_server(const Msg& m, comm::Topic topic, const Handler& handler) {
  const ServerState before = server_state();
  auto v = comm::from_msg(m);
  if (!v) {
    expect(!v.error().message.empty(), "rejection without a reason");
    rig().port.handlers_.on_rejected(comm::Rejection{topic, v.error().message});
    rig().node->process_events();
    expect(server_state() == before, "a rejected sample changed the server");
    return;
  }
  handler(*v);
  rig().node->process_events();
}

void handle(int topic, const Payload& p) {
  auto& r = rig();
  const auto now = r.clock.now();
  switch (topic) {
    case 0:
      if (auto m = decode<msg::TicketPubSubType>(p, "ticket")) {
        to_server(*m, comm::Topic::ticket, r.port.handlers_.on_ticket);
      }
      break;
    case 1:
      if (auto m = decode<msg::RobotPosePubSubType>(p, "pose")) {
        to_server(*m, comm::Topic::pose, r.port.handlers_.on_pose);
      }
      break;
    case 2:
      if (auto m = decode<msg::Grid8PubSubType>(p, "map")) {
        auto v = comm::from_msg(*m);
        expect(v || !v.error().message.empty(), "map rejected without a reason");
      }
      break;
    case 3:
      if (auto m = decode<msg::Grid16PubSubType>(p, "lane_mask")) {
        auto v = comm::from_msg(*m);
        expect(v || !v.error().message.empty(), "lane mask rejected without a reason");
      }
      break;
    case 4:
      if (auto m = decode<msg::RegionListPubSubType>(p, "regions")) {
        if (auto v = comm::from_msg(*m)) {
          r.client->set_regions(v->regions);
          (void)r.client->update({5.0, 0.0}, now);
          r.client->set_regions(site_regions());
        }
      }
      break;
    case 5:
      if (auto m = decode<msg::MultiRobotPubSubType>(p, "multi_robot")) {
        (void)comm::from_msg(*m);
      }
      break;
    case 6:
      if (auto m = decode<msg::TicketReplyPubSubType>(p, "ticket_reply")) {
        if (auto v = comm::from_msg(*m)) {
          for (const auto& t : r.client->on_reply(*v, now)) {
            expect(t.robot_id == "amr_a" && !t.region_ids.empty(), "client sends a bad ticket");
          }
        }
      }
      break;
    case 7:
      if (auto m = decode<msg::RegionStateListPubSubType>(p, "region_state")) {
        if (auto v = comm::from_msg(*m)) {
          (void)r.client->on_region_state(*v, now);
        }
      }
      break;
    case 8:
      if (auto m = decode<msg::GoalPubSubType>(p, "goal")) {
        comm::GoalSample g{m->robot_id(),
                           m->seq(),
                           static_cast<std::int64_t>(m->stamp_ns()),
                           {m->x_m(), m->y_m(), m->yaw_rad()}};
        (void)comm::check_goal(g);
      }
      break;
    case 9:
      if (auto m = decode<msg::LaserScanPubSubType>(p, "scan")) {
        comm::ScanSample s;
        s.angle_min_rad = m->angle_min_rad();
        s.angle_increment_rad = m->angle_increment_rad();
        s.range_min_m = m->range_min_m();
        s.range_max_m = m->range_max_m();
        s.ranges_m = m->ranges_m();
        (void)comm::check_scan(s);
      }
      break;
    case 10:
      if (auto m = decode<nav_msgs::msg::dds_::Path_PubSubType>(p, "plan")) {
        if (m->poses().size() <= comm::kMaxPlanPoses) {
          (void)comm::check_plan(comm::from_ros_path(*m, "amr_a"));
        }
      }
      break;
    case 11:
      if (auto m = decode<sensor_msgs::msg::dds_::LaserScan_PubSubType>(p, "ros scan")) {
        auto v = comm::ros2::scan_of(std::move(*m), {0.1, 0.0, 0.0});
        expect(v || !v.error().message.empty(), "ROS 2 scan rejected without a reason");
      }
      break;
    case 12:
      if (auto m = decode<geometry_msgs::msg::dds_::PoseStamped_PubSubType>(p, "goal_pose")) {
        auto v = comm::ros2::goal_of(*m, "map");
        expect(v || !v.error().message.empty(), "goal_pose rejected without a reason");
        expect(!v || (std::isfinite(v->x) && std::isfinite(v->y) && std::isfinite(v->yaw)),
               "goal_pose accepted with a non-finite pose");
      }
      break;
    case 13:
      if (auto m = decode<geometry_msgs::msg::dds_::PoseWithCovarianceStamped_PubSubType>(
              p, "initpose")) {
        auto v = comm::ros2::initial_pose_of(*m, "map");
        expect(v || !v.error().message.empty(), "initialpose rejected without a reason");
      }
      break;
    case 14:
      if (auto m = decode<tf2_msgs::msg::dds_::TFMessage_PubSubType>(p, "tf_static")) {
        static comm::ros2::StaticTransforms seen;  // grows like the face's, bounded by kMaxFrames
        seen.add(*m);
        expect(seen.size() <= comm::ros2::StaticTransforms::kMaxFrames, "tf_static unbounded");
        (void)seen.pose_in("amr_a/base_link", "amr_a/laser");
      }
      break;
    default:
      if (auto m = decode<msg::RobotStatusPubSubType>(p, "status")) {
        (void)m->state().size();
      }
      break;
  }
}

std::vector<std::uint8_t> valid_sample(int topic) {
  switch (topic) {
    case 0:
      return serialize<msg::TicketPubSubType>(valid_ticket());
    case 1:
      return serialize<msg::RobotPosePubSubType>(valid_pose());
    case 2:
      return serialize<msg::Grid8PubSubType>(valid_grid8());
    case 3:
      return serialize<msg::Grid16PubSubType>(valid_grid16());
    case 4:
      return serialize<msg::RegionListPubSubType>(valid_regions());
    case 5:
      return serialize<msg::MultiRobotPubSubType>(valid_fleet());
    case 6:
      return serialize<msg::TicketReplyPubSubType>(valid_reply());
    case 7:
      return serialize<msg::RegionStateListPubSubType>(valid_state());
    case 8:
      return serialize<msg::GoalPubSubType>(valid_goal());
    case 9:
      return serialize<msg::LaserScanPubSubType>(valid_scan());
    case 10:
      return serialize<nav_msgs::msg::dds_::Path_PubSubType>(valid_plan());
    case 11:
      return serialize<sensor_msgs::msg::dds_::LaserScan_PubSubType>(valid_ros_scan());
    case 12:
      return serialize<geometry_msgs::msg::dds_::PoseStamped_PubSubType>(valid_goal_pose());
    case 13:
      return serialize<geometry_msgs::msg::dds_::PoseWithCovarianceStamped_PubSubType>(
          valid_initial_pose());
    case 14:
      return serialize<tf2_msgs::msg::dds_::TFMessage_PubSubType>(valid_tf_static());
    default:
      return serialize<msg::RobotStatusPubSubType>(valid_status());
  }
}

constexpr int kTopics = 16;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  // The server logs rejections and denials to std::cerr; AMR_FUZZ_VERBOSE=1 keeps them.
  if (std::getenv("AMR_FUZZ_VERBOSE") == nullptr) {
    std::cerr.rdbuf(nullptr);
  }
  (void)rig();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) {
    return 0;
  }
  FuzzedDataProvider in(data, size);
  const int topic = in.ConsumeIntegralInRange(0, kTopics - 1);
  const int mode = in.ConsumeIntegralInRange(0, 3);
  handle(topic, make_payload(valid_sample(topic), mode, in));
  if (in.ConsumeBool()) {
    rig().clock.advance(core::from_seconds(0.5));  // grace and contention windows pass
    rig().node->tick();
  }
  return 0;
}
