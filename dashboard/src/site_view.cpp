#include "amr/dashboard/site_view.hpp"

#include <algorithm>
#include <chrono>

namespace amr::dashboard {
namespace {

std::int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

SiteView::SiteView(WallClock wall_ns) : wall_ns_(wall_ns ? std::move(wall_ns) : realtime_ns) {}

void SiteView::changed_live() {
  ++seq_;
  cv_.notify_all();
}

void SiteView::changed_site() {
  ++site_version_;
  changed_live();
}

void SiteView::add_event(std::string kind, std::string robot, std::string region,
                         std::string text) {
  events_.push_back(
      {wall_ns_(), std::move(kind), std::move(robot), std::move(region), std::move(text)});
  while (events_.size() > kMaxEvents) {
    events_.pop_front();
  }
}

void SiteView::set_map(const comm::Grid8Sample& map) {
  const std::lock_guard lock(mutex_);
  map_ = map;
  changed_site();
}

void SiteView::set_keepout(const comm::Grid8Sample& mask) {
  const std::lock_guard lock(mutex_);
  keepout_ = mask;
  changed_site();
}

void SiteView::set_lanes(const comm::Grid16Sample& mask) {
  const std::lock_guard lock(mutex_);
  lanes_ = mask;
  changed_site();
}

void SiteView::set_regions(const comm::RegionsSample& regions) {
  const std::lock_guard lock(mutex_);
  regions_ = regions.regions;
  changed_site();
}

void SiteView::set_operator_actions(bool on) {
  const std::lock_guard lock(mutex_);
  operator_actions_ = on;
  changed_site();
}

void SiteView::on_fleet(const std::vector<comm::FleetEntry>& fleet) {
  const std::lock_guard lock(mutex_);
  const std::int64_t now = wall_ns_();
  for (const comm::FleetEntry& e : fleet) {
    const std::string& id = e.pose.robot_id;
    auto [it, added] = robots_.try_emplace(id);
    RobotView& r = it->second;
    if (added) {
      add_event(e.alive ? "back" : "lost", id, "",
                e.alive ? id + " joined" : id + " is lost (liveliness lapsed)");
    } else if (r.alive != e.alive) {
      add_event(e.alive ? "back" : "lost", id, "",
                e.alive ? id + " is back" : id + " is lost (liveliness lapsed)");
    }
    if (added || r.pose.stamp_ns != e.pose.stamp_ns) {
      r.pose_rx_ns = now;
    }
    r.pose = e.pose;
    r.alive = e.alive;
  }
  changed_live();
}

void SiteView::on_region_state(const std::vector<traffic::RegionStatus>& states) {
  const std::lock_guard lock(mutex_);
  std::map<std::string, traffic::RegionStatus> next;
  for (const auto& s : states) {
    next[s.region_id] = s;
  }
  for (const auto& [id, s] : next) {
    const auto was_it = states_.find(id);
    const traffic::RegionStatus was =
        was_it != states_.end() ? was_it->second : traffic::RegionStatus{id, "", false, false, {}};
    if (was.holder != s.holder) {
      if (!was.holder.empty()) {
        add_event("release", was.holder, id, was.holder + " released " + id);
      }
      if (!s.holder.empty()) {
        add_event("grant", s.holder, id, s.holder + " granted " + id);
      }
    }
    if (s.holder_lost && !was.holder_lost && !s.holder.empty()) {
      add_event("lost", s.holder, id, id + " held by a lost robot (" + s.holder + ")");
    }
    for (const auto& q : s.queue) {
      if (std::find(was.queue.begin(), was.queue.end(), q) == was.queue.end()) {
        add_event(
            "queued", q, id,
            q + " queued for " + id + (s.holder.empty() ? "" : " (held by " + s.holder + ")"));
      }
    }
  }
  for (const auto& [id, was] : states_) {
    if (!next.contains(id) && !was.holder.empty()) {
      add_event("release", was.holder, id, was.holder + " released " + id);
    }
  }
  states_ = std::move(next);
  changed_live();
}

void SiteView::on_status(const comm::RobotStatusSample& status) {
  const std::lock_guard lock(mutex_);
  RobotView& r = robots_[status.robot_id];
  const std::string was = r.status ? r.status->faults : "";
  if (status.faults != was) {
    if (status.faults.empty()) {
      add_event("fault_cleared", status.robot_id, "", status.robot_id + ": faults cleared");
    } else {
      add_event("fault", status.robot_id, "", status.robot_id + ": " + status.faults);
    }
  }
  if (r.pose.robot_id.empty()) {  // not relayed yet: place it where it says it is
    r.pose.robot_id = status.robot_id;
    r.pose.pose = status.pose;
  }
  r.status = status;
  changed_live();
}

void SiteView::on_plan(const comm::PlanSample& plan) {
  const std::lock_guard lock(mutex_);
  RobotView& r = robots_[plan.robot_id];
  if (r.pose.robot_id.empty()) {
    r.pose.robot_id = plan.robot_id;
  }
  r.plan = plan.poses;
  changed_live();
}

void SiteView::on_server_presence(bool present) {
  const std::lock_guard lock(mutex_);
  if (server_present_ && *server_present_ == present) {
    return;
  }
  if (server_present_ || !present) {
    add_event(present ? "server_back" : "server_lost", "", "",
              present ? "traffic server is back" : "traffic server lost");
  }
  server_present_ = present;
  changed_live();
}

std::uint64_t SiteView::seq() const {
  const std::lock_guard lock(mutex_);
  return seq_;
}

bool SiteView::wait_change(std::uint64_t seen, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return seq_ > seen; });
}

std::vector<std::string> SiteView::robot_ids() const {
  const std::lock_guard lock(mutex_);
  std::vector<std::string> ids;
  for (const auto& [id, r] : robots_) {
    ids.push_back(id);
  }
  return ids;
}

std::optional<RobotView> SiteView::robot(const std::string& id) const {
  const std::lock_guard lock(mutex_);
  const auto it = robots_.find(id);
  if (it == robots_.end()) {
    return std::nullopt;
  }
  return it->second;
}

std::optional<traffic::RegionStatus> SiteView::region(const std::string& id) const {
  const std::lock_guard lock(mutex_);
  if (const auto it = states_.find(id); it != states_.end()) {
    return it->second;
  }
  for (const auto& r : regions_) {
    if (r.id == id) {
      return traffic::RegionStatus{id, "", false, false, {}};
    }
  }
  return std::nullopt;
}

std::vector<SiteEvent> SiteView::events() const {
  const std::lock_guard lock(mutex_);
  return {events_.begin(), events_.end()};
}

}  // namespace amr::dashboard
