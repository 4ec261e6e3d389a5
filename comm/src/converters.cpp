#include "amr/comm/converters.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace amr::comm {
namespace {

core::Error invalid(const std::string& what) {
  return core::make_error(core::ErrorCode::invalid_argument, what);
}

bool finite(double v) noexcept {
  return std::isfinite(v);
}

core::Result<core::GridGeometry> geometry_from(const msg::GridGeometry& g, std::size_t cells,
                                               const char* topic) {
  const std::string where = std::string(topic) + ".geometry";
  if (g.width() == 0 || g.height() == 0) {
    return invalid(where + ": width and height must be > 0, got " + std::to_string(g.width()) +
                   " x " + std::to_string(g.height()));
  }
  const std::size_t expected = static_cast<std::size_t>(g.width()) * g.height();
  if (expected > kMaxGridCells ||
      g.width() > static_cast<std::uint32_t>(std::numeric_limits<int>::max()) ||
      g.height() > static_cast<std::uint32_t>(std::numeric_limits<int>::max())) {
    return invalid(where + ": oversized grid " + std::to_string(g.width()) + " x " +
                   std::to_string(g.height()) + " (at most " + std::to_string(kMaxGridCells) +
                   " cells)");
  }
  if (cells != expected) {
    return invalid(std::string(topic) + ".data: " + std::to_string(cells) +
                   " cells, but geometry " + std::to_string(g.width()) + " x " +
                   std::to_string(g.height()) + " needs " + std::to_string(expected));
  }
  core::GridGeometry out;
  out.width = static_cast<int>(g.width());
  out.height = static_cast<int>(g.height());
  out.resolution_m = g.resolution_m();
  out.origin = {g.origin_x_m(), g.origin_y_m(), g.origin_yaw_rad()};
  if (auto s = out.validate(); !s) {
    return invalid(where + ": " + s.error().message);
  }
  return out;
}

core::Result<msg::GridGeometry> geometry_to(const core::GridGeometry& g, std::size_t cells,
                                            const char* topic) {
  if (auto s = g.validate(); !s) {
    return invalid(std::string(topic) + ".geometry: " + s.error().message);
  }
  if (cells != g.cell_count() || cells > kMaxGridCells) {
    return invalid(std::string(topic) + ".data: " + std::to_string(cells) + " cells for geometry " +
                   std::to_string(g.width) + " x " + std::to_string(g.height));
  }
  msg::GridGeometry m;
  m.width(static_cast<std::uint32_t>(g.width));
  m.height(static_cast<std::uint32_t>(g.height));
  m.resolution_m(g.resolution_m);
  m.origin_x_m(g.origin.x);
  m.origin_y_m(g.origin.y);
  m.origin_yaw_rad(g.origin.yaw);
  return m;
}

core::Status check_pose(const RobotPoseSample& p, const char* where) {
  if (!valid_robot_id(p.robot_id)) {
    return invalid(std::string(where) + ".robot_id: \"" + p.robot_id +
                   "\" is not a valid robot id ([A-Za-z_][A-Za-z0-9_]*)");
  }
  if (!core::is_finite(p.pose) || !core::is_finite(p.twist)) {
    return invalid(std::string(where) + ": non-finite pose or velocity from " + p.robot_id);
  }
  if (!finite(p.radius_m) || p.radius_m <= 0.0) {
    return invalid(std::string(where) + ".radius_m: expected > 0, got " +
                   std::to_string(p.radius_m));
  }
  return {};
}

template <class T>
T stamp_cast(std::int64_t v) {
  return static_cast<T>(v < 0 ? 0 : v);
}

core::Result<traffic::ReplyReason> reason_from(const std::string& s) {
  using R = traffic::ReplyReason;
  for (const R r : {R::none, R::unknown_region, R::stale_seq, R::duplicate, R::not_holder,
                    R::invalid_ticket, R::operator_release, R::lost_outside, R::region_removed,
                    R::storage_error, R::stale_epoch, R::restarting}) {
    if (traffic::to_string(r) == s) {
      return r;
    }
  }
  return invalid("ticket_reply.reason: unknown reason \"" + s + "\"");
}

}  // namespace

core::Result<msg::RobotPose> to_msg(const RobotPoseSample& p) {
  if (auto s = check_pose(p, "pose"); !s) {
    return s.error();
  }
  msg::RobotPose m;
  m.robot_id(p.robot_id);
  m.stamp_ns(stamp_cast<std::uint64_t>(p.stamp_ns));
  m.x_m(p.pose.x);
  m.y_m(p.pose.y);
  m.yaw_rad(p.pose.yaw);
  m.v_mps(p.twist.v);
  m.w_radps(p.twist.w);
  m.radius_m(p.radius_m);
  return m;
}

core::Result<RobotPoseSample> from_msg(const msg::RobotPose& m) {
  RobotPoseSample p;
  p.robot_id = m.robot_id();
  p.stamp_ns = static_cast<std::int64_t>(m.stamp_ns());
  p.pose = {m.x_m(), m.y_m(), m.yaw_rad()};
  p.twist = {m.v_mps(), m.w_radps()};
  p.radius_m = m.radius_m();
  if (auto s = check_pose(p, "pose"); !s) {
    return s.error();
  }
  return p;
}

core::Result<msg::Grid8> to_msg(const Grid8Sample& g) {
  auto geometry = geometry_to(g.grid.geometry(), g.grid.size(), "grid8");
  if (!geometry) {
    return geometry.error();
  }
  msg::Grid8 m;
  m.stamp_ns(stamp_cast<std::uint64_t>(g.stamp_ns));
  m.version(g.version);
  m.frame_id("map");
  m.geometry(*geometry);
  m.data().assign(g.grid.cells().begin(), g.grid.cells().end());
  return m;
}

core::Result<Grid8Sample> from_msg(const msg::Grid8& m) {
  auto geometry = geometry_from(m.geometry(), m.data().size(), "grid8");
  if (!geometry) {
    return geometry.error();
  }
  Grid8Sample g;
  g.grid = core::Grid<std::uint8_t>(*geometry);
  std::copy(m.data().begin(), m.data().end(), g.grid.data());
  g.version = m.version();
  g.stamp_ns = static_cast<std::int64_t>(m.stamp_ns());
  return g;
}

core::Result<msg::Grid16> to_msg(const Grid16Sample& g) {
  auto geometry = geometry_to(g.grid.geometry(), g.grid.size(), "grid16");
  if (!geometry) {
    return geometry.error();
  }
  msg::Grid16 m;
  m.stamp_ns(stamp_cast<std::uint64_t>(g.stamp_ns));
  m.version(g.version);
  m.frame_id("map");
  m.geometry(*geometry);
  m.data().assign(g.grid.cells().begin(), g.grid.cells().end());
  return m;
}

core::Result<Grid16Sample> from_msg(const msg::Grid16& m) {
  auto geometry = geometry_from(m.geometry(), m.data().size(), "grid16");
  if (!geometry) {
    return geometry.error();
  }
  const auto& data = m.data();
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (data[i] > 35999 && data[i] != 65535) {
      return invalid("grid16.data[" + std::to_string(i) + "]: lane angle " +
                     std::to_string(data[i]) + " outside 0..35999 (65535 = no lane)");
    }
  }
  Grid16Sample g;
  g.grid = core::Grid<std::uint16_t>(*geometry);
  std::copy(data.begin(), data.end(), g.grid.data());
  g.version = m.version();
  g.stamp_ns = static_cast<std::int64_t>(m.stamp_ns());
  return g;
}

core::Result<msg::RegionList> to_msg(const RegionsSample& r) {
  msg::RegionList m;
  m.stamp_ns(stamp_cast<std::uint64_t>(r.stamp_ns));
  m.version(r.version);
  for (const auto& region : r.regions) {
    msg::RegionDef d;
    d.id(region.id);
    for (const auto& v : region.hull.vertices()) {
      msg::Point2 p;
      p.x_m(v.x);
      p.y_m(v.y);
      d.vertices().push_back(p);
    }
    d.margin_m(region.margin_m);
    for (const auto& w : region.wait_points) {
      msg::Point2 p;
      p.x_m(w.x);
      p.y_m(w.y);
      d.wait_points().push_back(p);
    }
    m.regions().push_back(std::move(d));
  }
  auto check = from_msg(m);
  if (!check) {
    return check.error();
  }
  return m;
}

core::Result<RegionsSample> from_msg(const msg::RegionList& m) {
  RegionsSample out;
  out.version = m.version();
  out.stamp_ns = static_cast<std::int64_t>(m.stamp_ns());
  std::set<std::string> ids;
  for (std::size_t i = 0; i < m.regions().size(); ++i) {
    const auto& d = m.regions()[i];
    const std::string where = "regions[" + std::to_string(i) + "]";
    if (d.id().empty() || !ids.insert(d.id()).second) {
      return invalid(where + ".id: empty or duplicate \"" + d.id() + "\"");
    }
    std::vector<core::Vec2> pts;
    for (const auto& p : d.vertices()) {
      pts.push_back({p.x_m(), p.y_m()});
    }
    auto hull = core::ConvexPolygon::from_points(pts);
    if (!hull) {
      return invalid(where + ".vertices: " + hull.error().message);
    }
    if (!finite(d.margin_m()) || d.margin_m() < 0.0) {
      return invalid(where + ".margin_m: expected a finite value >= 0");
    }
    std::vector<core::Vec2> waits;
    for (const auto& p : d.wait_points()) {
      if (!finite(p.x_m()) || !finite(p.y_m())) {
        return invalid(where + ".wait_points: non-finite point");
      }
      waits.push_back({p.x_m(), p.y_m()});
    }
    out.regions.push_back(core::Region{d.id(), std::move(*hull), d.margin_m(), std::move(waits)});
  }
  return out;
}

core::Result<msg::MultiRobot> to_msg(const std::vector<FleetEntry>& fleet, std::int64_t stamp_ns) {
  msg::MultiRobot m;
  m.stamp_ns(stamp_cast<std::uint64_t>(stamp_ns));
  for (const auto& e : fleet) {
    auto pose = to_msg(e.pose);
    if (!pose) {
      return pose.error();
    }
    msg::FleetEntry entry;
    entry.pose(*pose);
    entry.alive(e.alive);
    m.robots().push_back(std::move(entry));
  }
  return m;
}

core::Result<std::vector<FleetEntry>> from_msg(const msg::MultiRobot& m) {
  std::vector<FleetEntry> out;
  for (const auto& e : m.robots()) {
    auto pose = from_msg(e.pose());
    if (!pose) {
      return invalid("multi_robot: " + pose.error().message);
    }
    out.push_back({std::move(*pose), e.alive()});
  }
  return out;
}

core::Result<msg::Ticket> to_msg(const traffic::Ticket& t) {
  if (!valid_robot_id(t.robot_id) || t.region_ids.empty()) {
    return invalid("ticket: robot id \"" + t.robot_id + "\" invalid or no region named");
  }
  msg::Ticket m;
  m.robot_id(t.robot_id);
  m.region_ids(t.region_ids);
  m.action(t.action == traffic::TicketAction::reserve ? msg::TICKET_RESERVE : msg::TICKET_RELEASE);
  m.session(t.session);
  m.seq(t.seq);
  m.priority(t.priority);
  m.server_epoch(t.server_epoch);
  m.waited_ns(static_cast<std::uint64_t>(std::max<std::int64_t>(t.waited.count(), 0)));
  return m;
}

core::Result<traffic::Ticket> from_msg(const msg::Ticket& m) {
  if (!valid_robot_id(m.robot_id())) {
    return invalid("ticket.robot_id: \"" + m.robot_id() + "\" is not a valid robot id");
  }
  traffic::Ticket t;
  t.robot_id = m.robot_id();
  t.region_ids = m.region_ids();
  switch (m.action()) {
    case msg::TICKET_RESERVE:
      t.action = traffic::TicketAction::reserve;
      break;
    case msg::TICKET_RELEASE:
      t.action = traffic::TicketAction::release;
      break;
    default:
      return invalid("ticket.action: unknown value " +
                     std::to_string(static_cast<std::uint32_t>(m.action())));
  }
  t.session = m.session();
  t.seq = m.seq();
  t.priority = m.priority();
  t.server_epoch = m.server_epoch();
  // The arbiter caps what it believes (ArbiterConfig::max_waited_s); here only the range.
  t.waited = core::Nanoseconds(static_cast<std::int64_t>(
      std::min<std::uint64_t>(m.waited_ns(), std::numeric_limits<std::int64_t>::max())));
  return t;  // region ids are checked by the arbiter, which answers with a denial
}

core::Result<msg::TicketReply> to_msg(const traffic::TicketReply& r) {
  msg::TicketReply m;
  m.robot_id(r.robot_id);
  m.region_ids(r.region_ids);
  m.session(r.session);
  m.seq(r.seq);
  switch (r.status) {
    case traffic::ReplyStatus::granted:
      m.status(msg::REPLY_GRANTED);
      break;
    case traffic::ReplyStatus::queued:
      m.status(msg::REPLY_QUEUED);
      break;
    case traffic::ReplyStatus::denied:
      m.status(msg::REPLY_DENIED);
      break;
    case traffic::ReplyStatus::released:
      m.status(msg::REPLY_RELEASED);
      break;
  }
  m.reason(std::string(traffic::to_string(r.reason)));
  m.queue_place(r.queue_place);
  m.detail(r.detail);
  m.stamp_ns(stamp_cast<std::uint64_t>(r.stamp_ns));
  m.server_epoch(r.server_epoch);
  return m;
}

core::Result<traffic::TicketReply> from_msg(const msg::TicketReply& m) {
  traffic::TicketReply r;
  r.robot_id = m.robot_id();
  r.region_ids = m.region_ids();
  r.session = m.session();
  r.seq = m.seq();
  switch (m.status()) {
    case msg::REPLY_GRANTED:
      r.status = traffic::ReplyStatus::granted;
      break;
    case msg::REPLY_QUEUED:
      r.status = traffic::ReplyStatus::queued;
      break;
    case msg::REPLY_DENIED:
      r.status = traffic::ReplyStatus::denied;
      break;
    case msg::REPLY_RELEASED:
      r.status = traffic::ReplyStatus::released;
      break;
    default:
      return invalid("ticket_reply.status: unknown value " +
                     std::to_string(static_cast<std::uint32_t>(m.status())));
  }
  auto reason = reason_from(m.reason());
  if (!reason) {
    return reason.error();
  }
  r.reason = *reason;
  r.queue_place = m.queue_place();
  r.detail = m.detail();
  r.stamp_ns = static_cast<std::int64_t>(m.stamp_ns());
  r.server_epoch = m.server_epoch();
  return r;
}

core::Result<msg::RegionStateList> to_msg(const std::vector<traffic::RegionStatus>& states,
                                          std::int64_t stamp_ns) {
  msg::RegionStateList m;
  m.stamp_ns(stamp_cast<std::uint64_t>(stamp_ns));
  for (const auto& s : states) {
    msg::RegionState r;
    r.region_id(s.region_id);
    r.holder(s.holder);
    r.holder_lost(s.holder_lost);
    r.holder_unconfirmed(s.holder_unconfirmed);
    r.queue(s.queue);
    m.regions().push_back(std::move(r));
  }
  return m;
}

core::Result<std::vector<traffic::RegionStatus>> from_msg(const msg::RegionStateList& m) {
  std::vector<traffic::RegionStatus> out;
  for (const auto& r : m.regions()) {
    if (r.region_id().empty()) {
      return invalid("region_state: empty region id");
    }
    out.push_back({r.region_id(), r.holder(), r.holder_lost(), r.holder_unconfirmed(), r.queue()});
  }
  return out;
}

}  // namespace amr::comm
