#include "amr/robot/robot_node.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "amr/core/angles.hpp"

namespace amr::robot {

namespace {

// The global costmap leaves out the yaw-dependent lane filter and the region filter: the
// global planner evaluates both itself (lane rule per edge direction, region stops).
config::CostmapConfig global_layers(config::CostmapConfig c) {
  std::erase_if(c.layers, [](const std::string& l) { return l == "lane" || l == "region"; });
  return c;
}

// The static route check: what cannot move (map, keep-outs) and its inflation. Robots,
// sensed obstacles and held regions are temporary and stay out.
config::CostmapConfig static_layers(config::CostmapConfig c) {
  std::erase_if(c.layers, [](const std::string& l) {
    return l != "static" && l != "prohibition" && l != "inflation";
  });
  return c;
}

// The footprint the robot plans with (inscribed radius, DWA) is the padded one.
config::CostmapConfig local_layers(config::CostmapConfig c, const std::vector<std::string>& l) {
  if (!l.empty()) {
    c.layers = l;
  }
  c.robot_radius_m += c.footprint_padding_m;
  c.footprint_padding_m = 0.0;
  return c;
}

double padded_radius(const config::RobotConfig& c) {
  return c.costmap.robot_radius_m + c.costmap.footprint_padding_m;
}

planning::GlobalPlannerParams planner_params(const config::RobotConfig& c) {
  planning::GlobalPlannerParams p =
      planning::GlobalPlannerParams::from_config(c.planning, costmap::lane_rule_of(c.costmap));
  // Without wait points a robot waits one body width beside its path, not in the region's
  // mouth where the robot leaving the region has to pass.
  p.wait_offset_m = 2.0 * (c.costmap.robot_radius_m + c.costmap.footprint_padding_m);
  return p;
}

Eigen::Matrix3d initial_covariance(const RobotNodeOptions& o) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov(0, 0) = o.initial_sigma_xy_m * o.initial_sigma_xy_m;
  cov(1, 1) = o.initial_sigma_xy_m * o.initial_sigma_xy_m;
  cov(2, 2) = o.initial_sigma_yaw_rad * o.initial_sigma_yaw_rad;
  return cov;
}

}  // namespace

RobotNode::RobotNode(RobotNodeOptions options, firmware_if::WheelModuleDriver& driver,
                     comm::RobotPort& port, RobotInbox& inbox, const comm::Grid8Sample& map)
    : options_(std::move(options)),
      driver_(driver),
      port_(port),
      inbox_(inbox),
      controller_(driver, options_.config.wheels, options_.config.control),
      amcl_(
          std::make_unique<localization::Amcl>(options_.config.amcl, map.grid, options_.amcl_seed)),
      global_(costmap::build_costmap(
          global_layers(local_layers(options_.config.costmap, options_.layers)),
          map.grid.geometry(), false, options_.robot_id)),
      local_(costmap::build_costmap(local_layers(options_.config.costmap, options_.layers),
                                    map.grid.geometry(), true, options_.robot_id)),
      static_(costmap::build_costmap(
          static_layers(global_layers(local_layers(options_.config.costmap, options_.layers))),
          map.grid.geometry(), false, options_.robot_id)),
      client_(std::make_unique<traffic::RegionClient>(
          traffic::RegionClientConfig{options_.robot_id, options_.priority, core::from_seconds(1.0),
                                      core::from_seconds(2.0)},
          std::vector<core::Region>{}, options_.session)),
      planner_(planner_params(options_.config)),
      dwa_(options_.config.dwa, padded_radius(options_.config)),
      guard_(
          options_.config.planning.ticket_request_distance_m,
          options_.config.planning.stop_tolerance_m,
          [this](const std::string& region_id) { pending_region_requests_.push_back(region_id); }),
      recovery_(options_.config.planning.recovery, options_.config.planning.progress_checker) {
  const core::Nanoseconds stamp{map.stamp_ns};
  for (auto* built : {&global_, &local_, &static_}) {
    if (built->layers.static_layer != nullptr) {
      (void)built->layers.static_layer->set_map(map.grid, stamp);
    }
  }
  (void)amcl_->set_initial_pose(options_.initial_pose, initial_covariance(options_));
  health_.write(amcl_->health());
  // Odometry starts at the origin: the map frame is the start pose until AMCL corrects it.
  Estimate start;
  start.map_from_odom = options_.initial_pose;
  start.valid = true;
  start.pose = options_.initial_pose;
  const Eigen::Matrix3d cov = initial_covariance(options_);
  for (int i = 0; i < 9; ++i) {
    start.covariance[static_cast<std::size_t>(i)] = cov(i / 3, i % 3);
  }
  start.updates = 1;
  estimate_.write(start);
  planner_.reserve(map.grid.size());
  const double radius = padded_radius(options_.config);
  (void)global_.costmap->set_robot_pose(options_.initial_pose, radius, core::Nanoseconds{0});
  (void)local_.costmap->set_robot_pose(options_.initial_pose, radius, core::Nanoseconds{0});
  local_path_.reserve(4096);
  rear_path_.reserve(64);
}

firmware_if::WheelModuleDriver::BootProgress RobotNode::poll_boot(core::Nanoseconds now) {
  return driver_.poll_boot(now);
}

core::Pose2 RobotNode::pose() const noexcept {
  const Estimate e = estimate_.read();
  return core::compose(e.map_from_odom, controller_.outputs().odometry.pose);
}

void RobotNode::on_scan(const localization::LaserScan& scan, core::Nanoseconds now) {
  const core::Pose2 odom = controller_.outputs().odometry.pose;
  take_initial_pose(odom, now);
  // The other robots where they were when the scan was taken: each sent pose moved on by its
  // speed over the time since its stamp (both stamps on the clock publish_pose uses),
  // limited to half a second so a stale or skewed stamp cannot throw a disc across the map.
  const FleetDiscs fleet = fleet_discs_.read();
  const std::int64_t scan_stamp_ns = now.count() + options_.stamp_offset_ns;
  for (std::size_t i = 0; i < fleet.count; ++i) {
    const FleetDisc& f = fleet.robots[i];
    const double dt = std::clamp(static_cast<double>(scan_stamp_ns - f.stamp_ns) * 1e-9, -0.5, 0.5);
    disc_buffer_[i] = {{f.pose.x + f.v_mps * std::cos(f.pose.yaw) * dt,
                        f.pose.y + f.v_mps * std::sin(f.pose.yaw) * dt},
                       f.radius_m};
  }
  const auto result = amcl_->update(odom, scan, {disc_buffer_.data(), fleet.count});
  health_.write(amcl_->health());
  Estimate e = estimate_.read();
  if (result.updated() && amcl_->estimate().valid) {
    publish_estimate(e, odom, now);
  }
  const core::Pose2 pose = core::compose(e.map_from_odom, odom);

  // The same scan, in the map frame, for the obstacle layers.
  costmap::LaserScan& cs = scan_buffer_;
  cs.ranges_m.resize(scan.ranges.size());
  cs.angles_rad.resize(scan.ranges.size());
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    cs.ranges_m[i] = static_cast<float>(scan.ranges[i]);
    cs.angles_rad[i] = static_cast<float>(scan.bearing(i));
  }
  cs.sensor_pose = core::compose(pose, scan.sensor_pose);
  cs.range_max_m = static_cast<float>(scan.range_max);
  cs.stamp = now;
  const double radius = padded_radius(options_.config);
  for (auto* built : {&global_, &local_}) {
    if (built->layers.obstacle != nullptr) {
      (void)built->layers.obstacle->set_scan(cs);
    }
    (void)built->costmap->set_robot_pose(pose, radius, now);
  }
}

void RobotNode::on_no_scan(core::Nanoseconds now) {
  take_initial_pose(controller_.outputs().odometry.pose, now);
  const core::Pose2 p = pose();
  const double radius = padded_radius(options_.config);
  for (auto* built : {&global_, &local_}) {
    (void)built->costmap->set_robot_pose(p, radius, now);
  }
}

void RobotNode::compose(core::Nanoseconds now) {
  (void)global_.costmap->update(now);
  (void)local_.costmap->update(now);
}

void RobotNode::set_mission(Mission mission) {
  mission_ = std::move(mission);
  step_ = 0;
  step_started_ = false;
  have_plan_ = false;
  yield_.reset();
  yield_requested_ = false;
  idle_home_.reset();
  idle_facing_.clear();
}

std::string RobotNode::send_tickets(const std::vector<traffic::Ticket>& tickets) {
  std::string problem;
  for (const auto& t : tickets) {
    if (auto s = port_.send_ticket(t); !s) {  // the last failure, as status always showed
      problem = "ticket not sent: " + s.error().message;
    }
  }
  return problem;
}

void RobotNode::send(const std::vector<traffic::Ticket>& tickets) {
  if (std::string problem = send_tickets(tickets); !problem.empty()) {
    last_problem_ = std::move(problem);
  }
}

void RobotNode::note_comm_problem(std::string problem) {
  const std::lock_guard lock(comm_problem_mutex_);
  comm_problem_ = std::move(problem);
}

void RobotNode::reply_from_listener(const traffic::TicketReply& reply, core::Nanoseconds now) {
  const std::lock_guard lock(client_mutex_);
  const std::vector<traffic::Ticket> follow_up = client_->on_reply(reply, now);
  // The layer first: a region taken away (released, or granted and handed back) is lethal
  // before the follow-up ticket (a new reserve) is even written.
  publish_grants(now);
  if (std::string problem = send_tickets(follow_up); !problem.empty()) {
    note_comm_problem(std::move(problem));
  }
}

/// The inbox's feed while RobotThreads runs the node: listener threads, stamped by the
/// threads' clock (the one every step's `now` comes from).
class RobotNode::ListenerFeed final : public InboxFeed {
 public:
  ListenerFeed(RobotNode& node, const core::Clock& clock) : node_(node), clock_(clock) {}
  void on_multi_robot(const std::vector<comm::FleetEntry>& fleet) override {
    node_.feed_fleet(fleet, clock_.now());
  }
  void on_ticket_reply(const traffic::TicketReply& reply) override {
    node_.reply_from_listener(reply, clock_.now());
  }
  bool on_prohibition_mask(const comm::Grid8Sample& mask) override {
    if (std::string problem = node_.feed_prohibition(mask.grid, clock_.now()); !problem.empty()) {
      node_.note_comm_problem(std::move(problem));
    }
    return true;
  }
  bool on_lane_mask(const comm::Grid16Sample& mask) override {
    if (std::string problem = node_.feed_lanes(mask.grid, clock_.now()); !problem.empty()) {
      node_.note_comm_problem(std::move(problem));
    }
    return true;
  }

 private:
  RobotNode& node_;
  const core::Clock& clock_;
};

RobotNode::~RobotNode() {
  feed_from_listeners(nullptr);
}

void RobotNode::feed_from_listeners(const core::Clock* clock) {
  if (clock == nullptr) {
    inbox_.attach(nullptr);  // returns once no listener is inside feed_
    feed_.reset();
    return;
  }
  auto feed = std::make_unique<ListenerFeed>(*this, *clock);
  inbox_.attach(feed.get());
  feed_ = std::move(feed);  // the previous feed (if any) is no longer reachable
}

void RobotNode::apply_inbox(core::Nanoseconds now) {
  InboxBatch in = inbox_.drain();
  {
    const std::lock_guard lock(comm_problem_mutex_);
    if (!comm_problem_.empty()) {
      last_problem_ = std::exchange(comm_problem_, {});
    }
  }
  if (in.map) {
    static_dirty_ = true;
    for (auto* built : {&global_, &local_, &static_}) {
      if (built->layers.static_layer != nullptr) {
        if (auto s = built->layers.static_layer->set_map(in.map->grid, now); !s) {
          last_problem_ = "map rejected: " + s.error().message;
        }
      }
    }
    have_plan_ = false;
  }
  if (in.prohibition_mask) {
    static_dirty_ = true;
    if (!in.prohibition_mask_fed) {
      if (std::string problem = feed_prohibition(in.prohibition_mask->grid, now);
          !problem.empty()) {
        last_problem_ = std::move(problem);
      }
    }
    have_plan_ = false;
  }
  if (in.lane_mask) {
    if (local_.layers.lane != nullptr) {
      if (!in.lane_mask_fed) {
        if (std::string problem = feed_lanes(in.lane_mask->grid, now); !problem.empty()) {
          last_problem_ = std::move(problem);
        }
      }
      // Only a robot with the lane filter enabled plans lane-aware.
      lanes_ = std::move(in.lane_mask->grid);
    }
    have_plan_ = false;
  }
  const std::lock_guard lock(client_mutex_);
  if (in.regions) {
    regions_ = in.regions->regions;
    client_->set_regions(regions_);
    if (local_.layers.region != nullptr) {
      if (auto s = local_.layers.region->set_regions(regions_, now); !s) {
        last_problem_ = "regions rejected: " + s.error().message;
      }
    }
    region_views_.clear();
    // Only a robot with the region filter enabled takes part in region traffic.
    if (local_.layers.region != nullptr) {
      for (const auto& r : regions_) {
        region_views_.push_back({&r, false});
      }
    }
    have_plan_ = false;
  }
  if (in.fleet) {
    feed_fleet(*in.fleet, now);
  }
  for (const auto& reply : in.replies) {
    send(client_->on_reply(reply, now));
  }
  if (in.region_state) {
    region_state_ = std::move(*in.region_state);
    send(client_->on_region_state(region_state_, now));
  }
  for (std::size_t i = 0; i < in.server_presence.size(); ++i) {
    if (in.server_presence[i] && i > 0 && !in.server_presence[i - 1]) {
      send(client_->on_server_restarted(now));
    }
  }
  for (const auto& r : in.rejections) {
    last_problem_ = "rejected message: " + r.reason;
  }
}

void RobotNode::update_grants(core::Nanoseconds now) {
  const std::lock_guard lock(client_mutex_);
  for (auto& view : region_views_) {
    view.held = client_->may_enter(view.region->id);
  }
  publish_grants(now);
}

void RobotNode::publish_grants(core::Nanoseconds now) {
  if (local_.layers.region == nullptr) {
    return;
  }
  costmap::GrantState grants;
  grants.stamp = now;
  for (const auto& r : regions_) {
    if (client_->may_enter(r.id)) {
      grants.held_by_me.push_back(r.id);
      continue;
    }
    for (const auto& s : region_state_) {
      if (s.region_id == r.id && !s.holder.empty() && s.holder != options_.robot_id) {
        grants.held_by_others.push_back(r.id);
      }
    }
  }
  // Only a change goes to the layer: every new grant state recomposes (and re-inflates) the
  // whole window.
  if (published_grants_ && published_grants_->held_by_me == grants.held_by_me &&
      published_grants_->held_by_others == grants.held_by_others) {
    return;
  }
  published_grants_ = grants;
  (void)local_.layers.region->set_grants(std::move(grants));
}

void RobotNode::publish_pose(core::Nanoseconds now, const core::Pose2& pose,
                             const core::Twist2& velocity) {
  comm::RobotPoseSample sample;
  sample.robot_id = options_.robot_id;
  sample.pose = pose;
  sample.twist = velocity;
  sample.radius_m = padded_radius(options_.config);
  sample.stamp_ns = now.count() + options_.stamp_offset_ns;
  if (auto s = port_.publish_pose(sample); !s) {
    last_problem_ = "pose not published: " + s.error().message;
  }
}

void RobotNode::command(core::Nanoseconds now, const core::Twist2& twist) {
  controller_.command({twist, now});
}

void RobotNode::set_dwa_source(const planning::DwaParamsWatcher* source) noexcept {
  dwa_source_ = source;
  dwa_seen_ = 0;
}

void RobotNode::plan_cycle(core::Nanoseconds now) {
  if (dwa_source_ != nullptr && dwa_source_->fetch_if_newer(dwa_seen_, dwa_live_)) {
    dwa_.set_params(dwa_live_);
  }
  apply_inbox(now);
  const core::Pose2 pose = this->pose();
  const control::ControlOutputs out = controller_.outputs();
  {
    const std::lock_guard lock(client_mutex_);
    send(client_->update(pose.position(), now));
  }
  update_grants(now);
  run_mission(now, pose, out.odometry.velocity);
  publish_pose(now, pose, out.odometry.velocity);

  RobotStatus s;
  s.state = state_;
  s.pose = pose;
  s.velocity = out.odometry.velocity;
  s.localized = estimate_.read().valid;
  s.step = step_;
  s.steps = mission_.size();
  s.mission_done = step_ >= mission_.size();
  s.waiting_for = state_ == NodeState::waiting_for_region || state_ == NodeState::waiting_for_robot
                      ? waiting_for_
                      : std::string();
  s.safety = out.state;
  s.stop_reason = out.reason;
  s.failed_steps = failed_steps_;
  s.stuck_events = recovery_.stuck_count();
  s.last_problem = last_problem_;
  s.local_planner = std::string(planning::to_string(last_dwa_));
  s.localization = health_.read();
  const std::lock_guard lock(status_mutex_);
  published_status_ = std::move(s);
}

void RobotNode::shutdown(core::Nanoseconds now) {
  command(now, {});
  mission_.clear();
  step_ = 0;
  const std::lock_guard lock(client_mutex_);
  send(client_->release_all(now));
}

RobotStatus RobotNode::status() const {
  const std::lock_guard lock(status_mutex_);
  return published_status_;
}

}  // namespace amr::robot
