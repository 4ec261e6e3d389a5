// libFuzzer target: garbage on the wire against the DDS <-> core converters and the traffic
// server's message handling (tickets, poses, liveliness, operator requests) and the robot
// side's region client (replies, region state). The fuzz input is decoded into a sequence of
// wire messages with NaN / inf / huge numbers, oversized and inconsistent grids, unknown or
// malformed robot and region ids, invalid enum values, and old / repeated seq numbers.
//
// Asserted (abort = finding): no crash (ASan + UBSan); a rejected message carries a reason that
// names its topic and leaves the server's state unchanged; an accepted grid is consistent and
// round-trips bit-exact; a ticket answered only with denials changes no region; whatever the
// server publishes passes the converters. Built and run by run_fuzz.sh (clang, libFuzzer).
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "amr/comm/converters.hpp"
#include "amr/traffic/region_client.hpp"
#include "server_node.hpp"

namespace {

using namespace amr;

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what.c_str());
  std::abort();
}

void expect(bool ok, const std::string& what) {
  if (!ok) {
    finding(what);
  }
}

/// A ServerPort that hands the node's handlers to the fuzzer and checks everything the node
/// publishes with the same converters the Fast DDS port uses.
class CapturePort final : public comm::ServerPort {
 public:
  core::Status start(comm::ServerHandlers handlers) override {
    handlers_ = std::move(handlers);
    return {};
  }
  core::Status watch_robot(const std::string& robot_id) override {
    expect(comm::valid_robot_id(robot_id), "server watches an invalid robot id " + robot_id);
    return {};
  }
  core::Status publish_map(const comm::Grid8Sample& g) override { return check(comm::to_msg(g)); }
  core::Status publish_prohibition_mask(const comm::Grid8Sample& g) override {
    return check(comm::to_msg(g));
  }
  core::Status publish_lane_mask(const comm::Grid16Sample& g) override {
    return check(comm::to_msg(g));
  }
  core::Status publish_regions(const comm::RegionsSample& r) override {
    return check(comm::to_msg(r));
  }
  core::Status publish_multi_robot(const std::vector<comm::FleetEntry>& fleet,
                                   std::int64_t stamp_ns) override {
    auto m = comm::to_msg(fleet, stamp_ns);
    expect(m.ok() && comm::from_msg(*m).ok(), "server relays a fleet the converters refuse");
    return {};
  }
  core::Status publish_robot_fleet(const std::string& /*robot_id*/,
                                   const std::vector<comm::FleetEntry>& fleet,
                                   std::int64_t stamp_ns) override {
    return publish_multi_robot(fleet, stamp_ns);
  }
  core::Status publish_ticket_reply(const traffic::TicketReply& reply) override {
    replies.push_back(reply);
    auto m = comm::to_msg(reply);
    expect(m.ok() && comm::from_msg(*m).ok(), "server sends a reply the converters refuse");
    return {};
  }
  core::Status publish_own_ticket_reply(const traffic::TicketReply& reply) override {
    return publish_ticket_reply(reply);
  }

  core::Status publish_region_state(const std::vector<traffic::RegionStatus>& states,
                                    std::int64_t stamp_ns) override {
    auto m = comm::to_msg(states, stamp_ns);
    expect(m.ok() && comm::from_msg(*m).ok(), "server sends a region state the converters refuse");
    return {};
  }

  /// What DdsServerPort does with a sample: convert, then hand on or report the rejection.
  template <class Msg, class Handler>
  bool deliver(const Msg& m, comm::Topic topic, const Handler& handler) {
    auto v = comm::from_msg(m);
    if (!v) {
      expect(!v.error().message.empty(), "rejection without a reason");
      if (handlers_.on_rejected) {
        handlers_.on_rejected(comm::Rejection{topic, v.error().message});
      }
      return false;
    }
    handler(*v);
    return true;
  }

  comm::ServerHandlers handlers_;
  std::vector<traffic::TicketReply> replies;

 private:
  template <class T>
  core::Status check(const core::Result<T>& m) {
    expect(m.ok(), "server publishes a message the converters refuse: " +
                       (m ? std::string() : m.error().message));
    return {};
  }
};

core::Region region(const std::string& id, std::vector<core::Vec2> pts, double margin) {
  return {id, std::move(core::ConvexPolygon::from_points(pts).value()), margin, {}};
}

struct Rig {
  Rig() {
    config.regions = "code:regions";
    config.map = "code:map";
    config.robots = {"amr_a"};
    sources.regions = [](const std::filesystem::path&) -> core::Result<std::vector<core::Region>> {
      return std::vector<core::Region>{
          region("narrow", {{4, -1}, {6, -1}, {6, 1}, {4, 1}}, 0.5),
          region("dock", {{10, 0}, {12, 0}, {12, 2}}, 0.3),
          region("lift", {{-3, -3}, {-1, -3}, {-1, -1}, {-3, -1}}, 0.0)};
    };
    sources.grid8 = [](const std::filesystem::path&) -> core::Result<core::Grid<std::uint8_t>> {
      core::GridGeometry g;
      g.width = 40;
      g.height = 30;
      return core::Grid<std::uint8_t>(g, 0);
    };
    node = std::make_unique<tools::TrafficServerNode>(config, sources, port, clock);
    if (!node->start().ok()) {
      finding("server node did not start");
    }
    client = std::make_unique<traffic::RegionClient>(
        traffic::RegionClientConfig{"amr_a", 1, core::from_seconds(1.0)},
        sources.regions("").value(), 7);
  }
  traffic::TrafficConfig config;
  traffic::MapSources sources;
  core::SimClock clock;
  CapturePort port;
  std::unique_ptr<tools::TrafficServerNode> node;
  std::unique_ptr<traffic::RegionClient> client;
};

// ----------------------------------------------------------------------- decoding the input

double number(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange(0, 7)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return in.ConsumeBool() ? std::numeric_limits<double>::infinity()
                              : -std::numeric_limits<double>::infinity();
    case 2:
      return in.ConsumeBool() ? 1e300 : -1e300;
    case 3:
      return std::numeric_limits<double>::denorm_min();
    case 4:
      return in.ConsumeFloatingPoint<double>();
    default:
      return in.ConsumeFloatingPointInRange(-20.0, 20.0);
  }
}

std::string robot_id(FuzzedDataProvider& in) {
  static const char* const kIds[] = {"amr_a", "amr_b", "amr_c", "", "9lives", "amr/x", "amr_a "};
  if (in.ConsumeIntegralInRange(0, 9) == 0) {
    return in.ConsumeRandomLengthString(40);
  }
  return kIds[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kIds) - 1)];
}

std::string region_id(FuzzedDataProvider& in) {
  static const char* const kIds[] = {"narrow", "dock", "lift", "", "moon", "narrow "};
  if (in.ConsumeIntegralInRange(0, 9) == 0) {
    return in.ConsumeRandomLengthString(40);
  }
  return kIds[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kIds) - 1)];
}

std::uint64_t seq_number(FuzzedDataProvider& in, std::uint64_t& counter) {
  switch (in.ConsumeIntegralInRange(0, 3)) {
    case 0:
      return counter;  // a repeat
    case 1:
      return counter > 3 ? counter - 3 : 0;  // out of order
    case 2:
      return in.ConsumeIntegral<std::uint64_t>();
    default:
      return ++counter;
  }
}

/// Dimensions: mostly small and consistent, sometimes huge, zero, or disagreeing with data.
struct Shape {
  std::uint32_t width, height;
  std::size_t cells;
};
Shape shape(FuzzedDataProvider& in) {
  Shape s{};
  if (in.ConsumeIntegralInRange(0, 4) == 0) {
    s.width = in.ConsumeIntegral<std::uint32_t>();
    s.height = in.ConsumeIntegral<std::uint32_t>();
  } else {
    s.width = in.ConsumeIntegralInRange<std::uint32_t>(0, 40);
    s.height = in.ConsumeIntegralInRange<std::uint32_t>(0, 40);
  }
  const std::size_t declared = static_cast<std::size_t>(s.width) * s.height;
  switch (in.ConsumeIntegralInRange(0, 3)) {
    case 0:
      s.cells = in.ConsumeIntegralInRange<std::size_t>(0, 4096);
      break;
    case 1:
      s.cells = declared <= 4096 ? declared + 1 : 7;
      break;
    default:
      s.cells = declared <= 4096 ? declared : 3;
  }
  return s;
}

amr::msg::GridGeometry geometry(FuzzedDataProvider& in, const Shape& s) {
  amr::msg::GridGeometry g;
  g.width(s.width);
  g.height(s.height);
  g.resolution_m(in.ConsumeBool() ? 0.05 : number(in));
  g.origin_x_m(in.ConsumeBool() ? 0.0 : number(in));
  g.origin_y_m(in.ConsumeBool() ? 0.0 : number(in));
  g.origin_yaw_rad(in.ConsumeBool() ? 0.0 : number(in));
  return g;
}

// ----------------------------------------------------------------------- one message each

/// What must not change when a message is rejected.
struct ServerState {
  std::vector<traffic::RegionStatus> regions;
  std::uint64_t arbiter_version;
  std::string status;
  bool operator==(const ServerState&) const = default;
};
/// The status text without its `wire:` section: a rejection is counted there by design.
std::string status_without_wire_counts(const std::string& status) {
  const auto at = status.find("wire:\n");
  if (at == std::string::npos) {
    return status;
  }
  auto end = at + 6;
  while (end < status.size() && status.compare(end, 2, "  ") == 0) {
    end = status.find('\n', end);
    end = end == std::string::npos ? status.size() : end + 1;
  }
  return status.substr(0, at) + status.substr(end);
}

ServerState state_of(Rig& rig) {
  return {rig.node->arbiter().region_states(), rig.node->arbiter().version(),
          status_without_wire_counts(rig.node->control("status"))};
}

void fuzz_ticket(Rig& rig, FuzzedDataProvider& in, std::uint64_t& counter) {
  amr::msg::Ticket m;
  m.robot_id(robot_id(in));
  const auto n = in.ConsumeIntegralInRange(0, 4);
  for (int i = 0; i < n; ++i) {
    m.region_ids().push_back(region_id(in));
  }
  m.action(static_cast<amr::msg::TicketAction>(in.ConsumeBool()
                                                   ? in.ConsumeIntegralInRange<std::uint32_t>(0, 1)
                                                   : in.ConsumeIntegral<std::uint32_t>()));
  m.session(in.ConsumeBool() ? 1 : in.ConsumeIntegral<std::uint64_t>());
  m.seq(seq_number(in, counter));
  m.priority(in.ConsumeIntegral<std::int32_t>());
  const ServerState before = state_of(rig);
  const std::size_t replies_before = rig.port.replies.size();
  const bool accepted = rig.port.deliver(m, comm::Topic::ticket, rig.port.handlers_.on_ticket);
  rig.node->process_events();
  if (!accepted) {
    expect(state_of(rig) == before, "a rejected ticket changed the server state");
    return;
  }
  bool all_denied = rig.port.replies.size() > replies_before;
  for (std::size_t i = replies_before; i < rig.port.replies.size(); ++i) {
    const auto& r = rig.port.replies[i];
    if (r.status == traffic::ReplyStatus::denied) {
      expect(r.reason != traffic::ReplyReason::none && !r.detail.empty(),
             "a denial without a reason");
    } else {
      all_denied = false;
    }
  }
  if (all_denied) {
    expect(rig.node->arbiter().region_states() == before.regions,
           "a denied ticket changed a region");
  }
}

void fuzz_pose(Rig& rig, FuzzedDataProvider& in) {
  amr::msg::RobotPose m;
  const std::string topic_robot = robot_id(in);
  m.robot_id(in.ConsumeBool() ? topic_robot : robot_id(in));
  m.stamp_ns(in.ConsumeBool() ? in.ConsumeIntegralInRange<std::uint64_t>(0, 1000)
                              : in.ConsumeIntegral<std::uint64_t>());
  m.x_m(number(in));
  m.y_m(number(in));
  m.yaw_rad(number(in));
  m.v_mps(in.ConsumeBool() ? 0.0 : number(in));
  m.w_radps(in.ConsumeBool() ? 0.0 : number(in));
  m.radius_m(in.ConsumeBool() ? 0.3 : number(in));
  const ServerState before = state_of(rig);
  const auto* track = rig.node->relay().find(topic_robot);
  const auto old = track != nullptr ? std::optional(*track) : std::nullopt;
  bool accepted = false;
  // As DdsServerPort: a pose must come on its own robot's topic.
  if (m.robot_id() == topic_robot) {
    accepted = rig.port.deliver(m, comm::Topic::pose, rig.port.handlers_.on_pose);
  }
  rig.node->process_events();
  if (!accepted) {
    expect(state_of(rig) == before, "a rejected pose changed the server state");
    return;
  }
  const auto* now = rig.node->relay().find(topic_robot);
  expect(now != nullptr && std::isfinite(now->pose.x) && std::isfinite(now->radius_m),
         "an accepted pose is not tracked with finite values");
  if (old && old->has_pose && static_cast<std::int64_t>(m.stamp_ns()) < old->stamp_ns) {
    expect(now->stamp_ns == old->stamp_ns && now->pose.x == old->pose.x,
           "an out-of-order pose replaced a newer one");
  }
}

template <class Msg, class Cell>
void fuzz_grid(FuzzedDataProvider& in, Cell max_cell) {
  const Shape s = shape(in);
  Msg m;
  m.stamp_ns(in.ConsumeIntegral<std::uint64_t>());
  m.version(in.ConsumeIntegral<std::uint32_t>());
  m.geometry(geometry(in, s));
  m.data().resize(s.cells);
  for (auto& c : m.data()) {
    c = in.ConsumeBool() ? static_cast<Cell>(0) : in.ConsumeIntegralInRange<Cell>(0, max_cell);
  }
  auto v = comm::from_msg(m);
  if (!v) {
    const std::string& why = v.error().message;
    expect(why.rfind("grid", 0) == 0, "grid rejection does not name the topic: " + why);
    return;
  }
  expect(v->grid.size() == m.data().size() &&
             v->grid.size() == static_cast<std::size_t>(s.width) * s.height,
         "accepted grid with inconsistent size");
  auto back = comm::to_msg(*v);
  expect(back.ok() && back->data() == m.data() && back->geometry() == m.geometry(),
         "accepted grid does not round-trip bit-exact");
}

void fuzz_regions(FuzzedDataProvider& in) {
  amr::msg::RegionList m;
  const auto n = in.ConsumeIntegralInRange(0, 4);
  for (int i = 0; i < n; ++i) {
    amr::msg::RegionDef d;
    d.id(region_id(in));
    const auto k = in.ConsumeIntegralInRange(0, 6);
    for (int j = 0; j < k; ++j) {
      amr::msg::Point2 p;
      p.x_m(number(in));
      p.y_m(number(in));
      d.vertices().push_back(p);
    }
    d.margin_m(in.ConsumeBool() ? 0.5 : number(in));
    if (in.ConsumeBool()) {
      amr::msg::Point2 w;
      w.x_m(number(in));
      w.y_m(number(in));
      d.wait_points().push_back(w);
    }
    m.regions().push_back(d);
  }
  auto v = comm::from_msg(m);
  if (!v) {
    expect(v.error().message.rfind("regions", 0) == 0,
           "regions rejection does not name the topic: " + v.error().message);
    return;
  }
  for (const auto& r : v->regions) {
    expect(!r.id.empty() && r.hull.vertices().size() >= 3 && std::isfinite(r.margin_m),
           "accepted a malformed region");
  }
  expect(comm::to_msg(*v).ok(), "accepted regions do not convert back");
}

void fuzz_multi_robot(FuzzedDataProvider& in) {
  amr::msg::MultiRobot m;
  const auto n = in.ConsumeIntegralInRange(0, 5);
  for (int i = 0; i < n; ++i) {
    amr::msg::FleetEntry e;
    e.pose().robot_id(robot_id(in));
    e.pose().x_m(number(in));
    e.pose().y_m(number(in));
    e.pose().yaw_rad(in.ConsumeBool() ? 0.0 : number(in));
    e.pose().radius_m(in.ConsumeBool() ? 0.3 : number(in));
    e.alive(in.ConsumeBool());
    m.robots().push_back(e);
  }
  auto v = comm::from_msg(m);
  if (!v) {
    expect(v.error().message.rfind("multi_robot", 0) == 0,
           "multi_robot rejection does not name the topic: " + v.error().message);
    return;
  }
  for (const auto& e : *v) {
    expect(std::isfinite(e.pose.pose.x) && e.pose.radius_m > 0.0, "accepted a bad fleet entry");
  }
}

/// The robot side: replies and region states from the wire into the region client.
void fuzz_robot_side(Rig& rig, FuzzedDataProvider& in, std::uint64_t& counter) {
  const auto now = rig.clock.now();
  if (in.ConsumeBool()) {
    amr::msg::TicketReply m;
    m.robot_id(in.ConsumeBool() ? "amr_a" : robot_id(in));
    m.region_ids().push_back(region_id(in));
    m.session(in.ConsumeBool() ? 7 : in.ConsumeIntegral<std::uint64_t>());
    m.seq(seq_number(in, counter));
    m.status(static_cast<amr::msg::ReplyStatus>(in.ConsumeIntegralInRange<std::uint32_t>(0, 5)));
    static const char* const kReasons[] = {"none", "stale_seq", "unknown_region", "bogus", ""};
    m.reason(kReasons[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kReasons) - 1)]);
    m.queue_place(in.ConsumeIntegral<std::uint32_t>());
    auto v = comm::from_msg(m);
    if (!v) {
      expect(v.error().message.rfind("ticket_reply", 0) == 0,
             "reply rejection does not name the topic: " + v.error().message);
      return;
    }
    for (const auto& t : rig.client->on_reply(*v, now)) {
      expect(t.robot_id == "amr_a" && !t.region_ids.empty(), "client sends a malformed ticket");
    }
  } else {
    amr::msg::RegionStateList m;
    const auto n = in.ConsumeIntegralInRange(0, 4);
    for (int i = 0; i < n; ++i) {
      amr::msg::RegionState s;
      s.region_id(region_id(in));
      s.holder(in.ConsumeBool() ? "amr_a" : robot_id(in));
      s.holder_lost(in.ConsumeBool());
      if (in.ConsumeBool()) {
        s.queue().push_back(robot_id(in));
      }
      m.regions().push_back(s);
    }
    auto v = comm::from_msg(m);
    if (!v) {
      expect(v.error().message.rfind("region_state", 0) == 0,
             "region state rejection does not name the topic: " + v.error().message);
      return;
    }
    (void)rig.client->on_region_state(*v, now);
  }
  (void)rig.client->update({number(in), number(in)}, now);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  // The server logs every rejection and denial to std::cerr: thousands per second here.
  // libFuzzer reports through C stdio, which stays. AMR_FUZZ_VERBOSE=1 keeps the log.
  if (std::getenv("AMR_FUZZ_VERBOSE") == nullptr) {
    std::cerr.rdbuf(nullptr);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // A fresh server per input: every input replays from the same start, so a finding
  // reproduces from its input file alone.
  Rig rig;
  FuzzedDataProvider in(data, size);
  std::uint64_t counter = 0;
  for (int step = 0; step < 64 && in.remaining_bytes() > 0; ++step) {
    switch (in.ConsumeIntegralInRange(0, 10)) {
      case 0:
      case 1:
      case 2:
        fuzz_ticket(rig, in, counter);
        break;
      case 3:
      case 4:
        fuzz_pose(rig, in);
        break;
      case 5: {
        const std::string id = robot_id(in);
        if (comm::valid_robot_id(id) && rig.port.handlers_.on_robot_liveliness) {
          rig.port.handlers_.on_robot_liveliness(id, in.ConsumeBool());
        }
        rig.node->process_events();
        break;
      }
      case 6:
        rig.clock.advance(core::from_seconds(in.ConsumeFloatingPointInRange(0.0, 5.0)));
        rig.node->tick();
        break;
      case 7:
        if (in.ConsumeBool()) {
          fuzz_grid<amr::msg::Grid8, std::uint8_t>(in, 255);
        } else {
          fuzz_grid<amr::msg::Grid16, std::uint16_t>(in, 65535);
        }
        break;
      case 8:
        if (in.ConsumeBool()) {
          fuzz_regions(in);
        } else {
          fuzz_multi_robot(in);
        }
        break;
      case 9:
        fuzz_robot_side(rig, in, counter);
        break;
      default: {
        const std::string reply = rig.node->control(in.ConsumeRandomLengthString(32));
        expect(reply.rfind("ok", 0) == 0 || reply.rfind("error", 0) == 0,
               "control reply starts with neither ok nor error: " + reply);
        break;
      }
    }
  }
  return 0;
}
