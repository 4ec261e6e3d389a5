// The two JSON documents of the dashboard's API (docs/dashboard.md "API").
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "amr/core/lane_rule.hpp"
#include "amr/dashboard/site_view.hpp"
#include "safe_json.hpp"

namespace amr::dashboard {
namespace {

using nlohmann::json;

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n =
        (static_cast<std::uint32_t>(bytes[i]) << 16U) |
        (i + 1 < bytes.size() ? static_cast<std::uint32_t>(bytes[i + 1]) << 8U : 0U) |
        (i + 2 < bytes.size() ? bytes[i + 2] : 0U);
    out += kAlphabet[(n >> 18U) & 63U];
    out += kAlphabet[(n >> 12U) & 63U];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6U) & 63U] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63U] : '=';
  }
  return out;
}

}  // namespace

std::string safe_dump(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

namespace {

json geometry(const core::GridGeometry& g) {
  return {{"width", g.width},
          {"height", g.height},
          {"resolution_m", g.resolution_m},
          {"origin", {g.origin.x, g.origin.y}},
          {"origin_yaw_rad", g.origin.yaw}};
}

json grid8(const comm::Grid8Sample& s) {
  json j = geometry(s.grid.geometry());
  j["version"] = s.version;
  j["cells"] = base64(s.grid.cells());
  return j;
}

/// [m] spacing of the lane arrows on the page; widened so a big site sends at most
/// kMaxArrows of them.
constexpr double kArrowSpacingM = 0.5;
constexpr std::size_t kMaxArrows = 4000;
/// [points] of each robot's plan in a live message.
constexpr std::size_t kMaxPlanPoints = 200;

json lanes(const comm::Grid16Sample& s) {
  const core::GridGeometry& g = s.grid.geometry();
  json j = geometry(g);
  j["version"] = s.version;
  std::vector<std::uint8_t> flags(g.cell_count());
  std::size_t lane_cells = 0;
  for (std::size_t i = 0; i < flags.size(); ++i) {
    flags[i] = s.grid.cells()[i] <= core::kMaxLanePixel ? 1 : 0;
    lane_cells += flags[i];
  }
  j["cells"] = base64(flags);
  int step = std::max(1, static_cast<int>(std::lround(kArrowSpacingM / g.resolution_m)));
  while (static_cast<double>(lane_cells) / (static_cast<double>(step) * step) >
         static_cast<double>(kMaxArrows)) {
    ++step;
  }
  // One arrow per step x step block that has lane cells, on the lane cell nearest the
  // block's centre: a one-cell lane between two sample rows still gets its arrows.
  json arrows = json::array();
  for (int by = 0; by < g.height; by += step) {
    for (int bx = 0; bx < g.width; bx += step) {
      std::optional<core::Cell> best;
      int best_d2 = 0;
      for (int y = by; y < std::min(by + step, g.height); ++y) {
        for (int x = bx; x < std::min(bx + step, g.width); ++x) {
          if (s.grid.at({x, y}) > core::kMaxLanePixel) {
            continue;
          }
          const int dx = 2 * (x - bx) - (step - 1);
          const int dy = 2 * (y - by) - (step - 1);
          if (!best || dx * dx + dy * dy < best_d2) {
            best = core::Cell{x, y};
            best_d2 = dx * dx + dy * dy;
          }
        }
      }
      if (best) {
        arrows.push_back({g.origin.x + (best->x + 0.5) * g.resolution_m,
                          g.origin.y + (best->y + 0.5) * g.resolution_m,
                          core::lane_pixel_to_rad(s.grid.at(*best))});
      }
    }
  }
  j["arrows"] = std::move(arrows);
  return j;
}

json points(const std::vector<core::Vec2>& ps) {
  json a = json::array();
  for (const auto& p : ps) {
    a.push_back({p.x, p.y});
  }
  return a;
}

json status_json(const comm::RobotStatusSample& s) {
  return {{"state", s.state},
          {"waiting_for", s.waiting_for},
          {"safety", s.safety},
          {"stop_reason", s.stop_reason},
          {"faults", s.faults},
          {"localized", s.localized},
          {"loc_uncertain", s.loc_uncertain},
          {"loc_std_xy_m", s.loc_std_xy_m},
          {"loc_std_yaw_rad", s.loc_std_yaw_rad},
          {"loc_explained", s.loc_explained},
          {"step", s.step},
          {"steps", s.steps},
          {"mission_done", s.mission_done},
          {"failed_steps", s.failed_steps},
          {"last_problem", s.last_problem},
          {"v_mps", s.velocity.v},
          {"stamp_ns", s.stamp_ns},
          {"goal_seq", s.goal_seq},
          {"goal_result", s.goal_result},
          {"goal_reason", s.goal_reason}};
}

}  // namespace

std::string SiteView::site_json() const {
  const std::lock_guard lock(mutex_);
  if (site_cache_version_ == site_version_) {
    return site_cache_;
  }
  json j;
  j["site_version"] = site_version_;
  j["operator_actions"] = operator_actions_;
  j["map"] = map_ ? grid8(*map_) : json(nullptr);
  j["keepout"] = keepout_ ? grid8(*keepout_) : json(nullptr);
  j["lanes"] = lanes_ ? lanes(*lanes_) : json(nullptr);
  json regions = json::array();
  for (const auto& r : regions_) {
    regions.push_back({{"id", r.id},
                       {"polygon", points(r.hull.vertices())},
                       {"margin_m", r.margin_m},
                       {"wait_points", points(r.wait_points)}});
  }
  j["regions"] = std::move(regions);
  site_cache_ = safe_dump(j);
  site_cache_version_ = site_version_;
  return site_cache_;
}

std::string SiteView::live_json(std::uint64_t* seq) const {
  const std::lock_guard lock(mutex_);
  if (seq != nullptr) {
    *seq = seq_;
  }
  if (live_cache_seq_ == seq_) {
    return live_cache_;
  }
  json j;
  j["seq"] = seq_;
  j["sent_ns"] = wall_ns_();
  j["site_version"] = site_version_;
  j["server"] = {{"present", server_present_.value_or(false)}};
  json robots = json::array();
  for (const auto& [id, r] : robots_) {
    // A plan has a pose per map cell; the page needs its shape, not every cell.
    json plan = json::array();
    const std::size_t stride = (r.plan.size() + kMaxPlanPoints - 1) / kMaxPlanPoints;
    for (std::size_t i = 0; i < r.plan.size(); i += std::max<std::size_t>(stride, 1)) {
      plan.push_back({r.plan[i].x, r.plan[i].y});
    }
    if (stride > 1) {
      plan.push_back({r.plan.back().x, r.plan.back().y});
    }
    robots.push_back({{"id", id},
                      {"x", r.pose.pose.x},
                      {"y", r.pose.pose.y},
                      {"yaw", r.pose.pose.yaw},
                      {"radius_m", r.pose.radius_m},
                      {"alive", r.alive},
                      {"pose_stamp_ns", r.pose.stamp_ns},
                      {"pose_rx_ns", r.pose_rx_ns},
                      {"status", r.status ? status_json(*r.status) : json(nullptr)},
                      {"plan", std::move(plan)}});
  }
  j["robots"] = std::move(robots);
  json regions = json::array();
  for (const auto& [id, s] : states_) {
    regions.push_back({{"id", id},
                       {"holder", s.holder},
                       {"holder_lost", s.holder_lost},
                       {"holder_unconfirmed", s.holder_unconfirmed},
                       {"queue", s.queue}});
  }
  j["regions"] = std::move(regions);
  json events = json::array();
  for (const auto& e : events_) {
    events.push_back({{"t_ns", e.t_ns},
                      {"kind", e.kind},
                      {"robot", e.robot},
                      {"region", e.region},
                      {"text", e.text}});
  }
  j["events"] = std::move(events);
  live_cache_ = safe_dump(j);
  live_cache_seq_ = seq_;
  return live_cache_;
}

}  // namespace amr::dashboard
