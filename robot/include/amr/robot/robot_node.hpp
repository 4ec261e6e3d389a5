#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "amr/comm/ports.hpp"
#include "amr/config/robot_config.hpp"
#include "amr/control/drive_controller.hpp"
#include "amr/core/seqlock.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"
#include "amr/localization/amcl.hpp"
#include "amr/localization/laser_scan.hpp"
#include "amr/localization/localization_health.hpp"
#include "amr/planning/dwa_params_watcher.hpp"
#include "amr/planning/dwa_planner.hpp"
#include "amr/planning/global_planner.hpp"
#include "amr/planning/recovery.hpp"
#include "amr/planning/region_entry.hpp"
#include "amr/robot/known_fleet.hpp"
#include "amr/robot/mission.hpp"
#include "amr/robot/robot_inbox.hpp"
#include "amr/traffic/region_client.hpp"

namespace amr::robot {

struct RobotNodeOptions {
  std::string robot_id;
  std::int32_t priority = 0;  ///< larger wins a contested region
  config::RobotConfig config;
  /// Costmap layers of the local costmap; the global one takes the same minus `lane` and
  /// `region` (the global planner evaluates lanes per edge direction and regions itself).
  std::vector<std::string> layers;
  core::Pose2 initial_pose{};  ///< AMCL starts around it (map frame)
  double initial_sigma_xy_m = 0.1;
  double initial_sigma_yaw_rad = 0.1;
  std::uint64_t session = 1;  ///< increases across restarts (RegionClient)
  std::uint64_t amcl_seed = 0x5EEDA3C1ULL;
  /// [ns] added to the step clock's `now` for the pose's stamp_ns: amrd runs its steps on
  /// CLOCK_MONOTONIC and passes (CLOCK_REALTIME - CLOCK_MONOTONIC) so /<robot>/pose carries
  /// wall time as DESIGN.md says; the simulator leaves 0 (simulated time).
  std::int64_t stamp_offset_ns = 0;
};

/// What status shows: the robot's own view of itself.
struct RobotStatus {
  NodeState state = NodeState::idle;
  core::Pose2 pose{};  ///< localized pose, map frame
  core::Twist2 velocity{};
  bool localized = false;
  std::size_t step = 0;  ///< index of the mission step being executed
  std::size_t steps = 0;
  bool mission_done = false;
  std::string waiting_for;  ///< region id (waiting_for_region) or robot id (waiting_for_robot)
  control::SafetyState safety = control::SafetyState::booting;
  control::StopReason stop_reason = control::StopReason::none;
  std::size_t failed_steps = 0;
  std::uint64_t stuck_events = 0;  ///< times the progress checker found no progress
  std::string last_problem;        ///< the newest planning / comm problem, for the operator
  std::string local_planner;       ///< the DWA's last status ("ok", "goal_reached", ...)
  localization::LocalizationHealth localization{};  ///< AMCL's health after its last update
};

/// AMCL's newest estimate as the localization thread hands it on (RobotNode::estimate()).
struct LocalizationEstimate {
  core::Pose2 map_from_odom{};  ///< [m, m, rad] the odom frame in the map frame
  bool valid = false;
  core::Pose2 pose{};  ///< [m, m, rad] AMCL's pose of the base at that update, map frame
  /// Of (x [m], y [m], yaw [rad]), row-major 3x3: AMCL's full covariance of `pose`.
  std::array<double, 9> covariance{};
  std::uint64_t updates = 0;   ///< +1 per new estimate (filter update or re-initialisation)
  core::Nanoseconds stamp{0};  ///< the step clock's `now` of that estimate
  /// The newest request_initial_pose() the localization thread took (0: none), and whether
  /// AMCL accepted it.
  std::uint64_t initial_pose_seq = 0;
  bool initial_pose_ok = false;
};

/// One robot, wired: wheel modules (through `driver`), control loop, odometry, AMCL, global and
/// local layered costmaps, region client and entry guard, A* and DWA, recovery, comm port.
///
/// The node is a set of steps, each owned by one thread (DESIGN.md "Threads"):
///   control     control_begin/control_end (lockstep) or control_cycle (threaded), 100 Hz
///   localization on_scan(), per lidar scan
///   costmap     compose()
///   planning    plan_cycle(), 10 Hz (also drains the comm inbox and publishes the pose)
///   comm        with feed_from_listeners(): fleet poses, ticket replies and masks straight
///               from the Fast DDS listeners into the layers (amrd); without it they wait in
///               the inbox for plan_cycle() (the lockstep simulator: its step order decides)
/// Steps share data only through single-writer lock-free buffers (the DriveController's
/// SeqLocks, the costmaps' snapshot buffers and input ports, a SeqLock for the estimate), so
/// amrd runs them on their own threads and the simulator runs them in a fixed order on one.
/// The one lock between steps is the region client's, shared by planning and comm only.
class RobotNode {
 public:
  /// Start-up (allocates): `map` is the static map as the server published it.
  RobotNode(RobotNodeOptions options, firmware_if::WheelModuleDriver& driver, comm::RobotPort& port,
            RobotInbox& inbox, const comm::Grid8Sample& map);
  ~RobotNode();
  RobotNode(const RobotNode&) = delete;
  RobotNode& operator=(const RobotNode&) = delete;

  // ---- control thread ------------------------------------------------------------------
  firmware_if::WheelModuleDriver::BootProgress poll_boot(core::Nanoseconds now);
  void control_begin(core::Nanoseconds now) noexcept { controller_.begin(now); }
  void control_end(core::Nanoseconds deadline) noexcept { controller_.end(deadline); }
  void control_cycle(core::Nanoseconds now) noexcept { controller_.cycle(now); }

  // ---- localization thread ---------------------------------------------------------------
  /// One lidar scan taken now: AMCL update with the odometry delta and the other robots'
  /// discs where they were at `now` (fleet-aware: beams on them are not map evidence), its
  /// health published (localization_health()), obstacle layers, own pose into both costmaps.
  void on_scan(const localization::LaserScan& scan, core::Nanoseconds now);
  /// No scan came (no lidar, or it dropped out): the pose from the newest estimate and the
  /// odometry since into both costmaps, so their windows follow the robot.
  void on_no_scan(core::Nanoseconds now);

  /// Any thread (a Fast DDS listener: rviz2's "2D Pose Estimate"): re-initialise AMCL around
  /// `pose` (map frame) with `covariance` (x, y, yaw, row-major). The localization thread
  /// takes the newest request at its next on_scan() / on_no_scan() (a SeqLock: lock-free and
  /// allocation-free on that thread; callers serialise on the node's initial_pose_mutex_, never
  /// taken by the localization thread); estimate() then says whether AMCL took it. Returns the
  /// request's number (> 0).
  std::uint64_t request_initial_pose(const core::Pose2& pose,
                                     const std::array<double, 9>& covariance);

  // ---- costmap thread ---------------------------------------------------------------------
  void compose(core::Nanoseconds now);

  // ---- planning thread ----------------------------------------------------------------------
  /// Applies what arrived, runs the mission, the region client and guard, plans, runs the DWA
  /// and commands the control loop; publishes the pose.
  void plan_cycle(core::Nanoseconds now);
  /// Replaces the mission (planning thread, or before the threads start).
  void set_mission(Mission mission);
  /// Clean stop: zero command, releases every region held or asked for.
  void shutdown(core::Nanoseconds now);
  /// Live DWA parameters (amrd's dwa.yaml, reloaded when it changes or on SIGHUP): each
  /// plan_cycle() starts by taking a newer set if there is one, lock-free and without
  /// allocating. Null (the default) keeps robot.yaml's dwa section. Set before the threads
  /// start; `source` outlives the node.
  void set_dwa_source(const planning::DwaParamsWatcher* source) noexcept;

  // ---- comm ----------------------------------------------------------------------------------
  /// Non-null: from now on the inbox hands fleet poses, ticket replies and masks to this node
  /// on the listener thread, stamped by `clock` (the threads' clock), so a cost update reaches
  /// the costmap layers without waiting for plan_cycle(). Null: back to the inbox (returns
  /// once no listener is inside the node). RobotThreads attaches at start, detaches at stop.
  void feed_from_listeners(const core::Clock* clock);

  // ---- any thread ---------------------------------------------------------------------------
  RobotStatus status() const;
  control::ControlOutputs control_outputs() const noexcept { return controller_.outputs(); }
  control::DriveController& controller() noexcept { return controller_; }
  const std::string& id() const noexcept { return options_.robot_id; }
  /// Localized pose (map frame), from the newest estimate and odometry since.
  core::Pose2 pose() const noexcept;
  /// AMCL's newest estimate with its covariance (lock-free, no allocation).
  LocalizationEstimate estimate() const noexcept { return estimate_.read(); }
  /// [ns] what amrd adds to the step clock for wall-clock stamps (RobotNodeOptions).
  std::int64_t stamp_offset_ns() const noexcept { return options_.stamp_offset_ns; }
  /// AMCL's health after its newest update (covariance, explained beams, beams excluded as
  /// other robots, `uncertain`). Lock-free, no allocation: the planning thread may poll it
  /// every cycle to slow down or hold before a region while uncertain.
  localization::LocalizationHealth localization_health() const noexcept { return health_.read(); }
  /// [robots] the most other robots AMCL is told about (the nearest to this one).
  static constexpr std::size_t kMaxFleetDiscs = 32;

  // ---- inspection (planning thread, or the simulator between steps) -------------------------
  costmap::LayeredCostmap& local_costmap() noexcept { return *local_.costmap; }
  costmap::LayeredCostmap& global_costmap() noexcept { return *global_.costmap; }
  const planning::GlobalPlan& plan() const noexcept { return plan_; }
  /// Not while feed_from_listeners() is on (a listener may be changing it).
  const traffic::RegionClient& region_client() const noexcept { return *client_; }

 private:
  class ListenerFeed;

  using Estimate = LocalizationEstimate;
  struct InitialPoseRequest {
    core::Pose2 pose{};
    std::array<double, 9> covariance{};
    std::uint64_t seq = 0;  ///< 0: none
  };
  /// Localization thread: applies a new request_initial_pose() (ros2_feed.cpp).
  void take_initial_pose(const core::Pose2& odom, core::Nanoseconds now) noexcept;
  /// Localization thread: AMCL's valid estimate after an update, as estimate_ holds it.
  void publish_estimate(Estimate& e, const core::Pose2& odom, core::Nanoseconds now) noexcept;
  /// Another robot from /multi_robot, as sent: pose and velocity at its stamp.
  struct FleetDisc {
    core::Pose2 pose{};         ///< [m, m, rad] map frame
    double v_mps = 0.0;         ///< [m/s] forward speed, to move it to the scan's stamp
    double radius_m = 0.0;      ///< [m]
    std::int64_t stamp_ns = 0;  ///< [ns] the sender's stamp (same base as publish_pose's)
  };
  struct FleetDiscs {
    std::array<FleetDisc, kMaxFleetDiscs> robots{};
    std::size_t count = 0;
  };
  /// The other robots as the fleet feed saw them last (fixed size: a SeqLock value), for the
  /// planning thread's "who blocks me" and yielding decisions.
  struct FleetView {
    static constexpr std::size_t kMax = 32;
    struct Entry {
      std::array<char, 32> id{};
      core::Pose2 pose{};
      double radius_m = 0.0;
      double speed_m_s = 0.0;
    };
    std::array<Entry, kMax> robots{};
    std::size_t count = 0;
  };

  void apply_inbox(core::Nanoseconds now);
  // Shared by apply_inbox() (planning thread) and ListenerFeed (comm thread); each input port
  // has one of the two as its writer at a time (RobotInbox routes a topic to one of them).
  void feed_fleet(const std::vector<comm::FleetEntry>& fleet, core::Nanoseconds now);
  std::string feed_prohibition(const core::Grid<std::uint8_t>& mask, core::Nanoseconds now);
  std::string feed_lanes(const core::Grid<std::uint16_t>& lanes, core::Nanoseconds now);
  void reply_from_listener(const traffic::TicketReply& reply, core::Nanoseconds now);
  void note_comm_problem(std::string problem);
  /// client_mutex_ held: the region layer's grant state from the client, when it changed.
  void publish_grants(core::Nanoseconds now);
  /// client_mutex_ held: sends in order; returns the last failure ("" when all went out).
  std::string send_tickets(const std::vector<traffic::Ticket>& tickets);
  /// Planning thread, client_mutex_ held: send_tickets(), a failure into last_problem_.
  void send(const std::vector<traffic::Ticket>& tickets);
  void publish_pose(core::Nanoseconds now, const core::Pose2& pose, const core::Twist2& velocity);
  void update_grants(core::Nanoseconds now);
  void run_mission(core::Nanoseconds now, const core::Pose2& pose, const core::Twist2& velocity);
  bool make_plan(const core::Pose2& from, const core::Pose2& goal);
  /// Planning thread: the static route check's costmap (map, keep-outs, inflation) after a
  /// map or keep-out change.
  void refresh_static(core::Nanoseconds now);
  /// The nearest other robot whose disc is within `reach_m` of the path ahead (none: "").
  std::string robot_blocking(const core::Pose2& pose) const;
  /// The heading a recovery rotation should face: the plan ahead, else the lane underfoot.
  std::optional<double> preferred_heading(const core::Pose2& pose) const;
  std::optional<core::Pose2> nearest_traversable(const core::Grid<std::uint8_t>& costs,
                                                 const core::Pose2& from, double reach_m) const;
  void next_step(core::Nanoseconds now);
  /// The recovery supervisor failed the goal: count it, say why, go to the next step.
  void fail_step(core::Nanoseconds now, const planning::NavDecision& d);
  /// The node state for a recovery decision: a recovery step, or waiting (for whom); asks to
  /// make way when the robot it waits for stands still too and this robot is the one to yield.
  NodeState waiting_state(core::Nanoseconds now, const planning::NavDecision& d,
                          const core::Pose2& pose);
  /// True when `me` makes way for `other` in a mutual block (both evaluate the same rule).
  static bool yields_to(const std::string& me, const std::string& other) noexcept;
  /// Finds a passing place and plans there instead of the goal.
  void start_yield(core::Nanoseconds now, const core::Pose2& pose);
  /// Making way: the other robot has gone by (or this one waited too long for it).
  bool yield_over(core::Nanoseconds now, const core::Pose2& pose, const core::Pose2& goal);
  /// A route to `goal` on the live global costmap (robots included) exists; plans into
  /// probe_plan_, leaves the followed plan alone.
  bool live_route_open(const core::Pose2& from, const core::Pose2& goal);
  /// Mission done: a robot standing still close by and facing this one for a few seconds is
  /// waiting for it (an idle robot parked in an aisle would block it for ever). Makes way to
  /// a passing place and, once that robot is by, goes back (idle_home_). True: it started.
  bool idle_make_way(core::Nanoseconds now, const core::Pose2& pose);
  /// Planning thread, every tick: when each fleet robot was last seen moving.
  void note_fleet_motion(core::Nanoseconds now);
  void end_idle_make_way(core::Nanoseconds now);
  /// Every cell within `r` cells of `c` is free (no inflation either).
  static bool open_around(const core::Grid<std::uint8_t>& costs, core::Cell c, int r);
  std::optional<core::Pose2> passing_place(const core::Grid<std::uint8_t>& costs,
                                           const core::Pose2& pose, const FleetView::Entry& other);
  bool rear_blocked(const core::Grid<std::uint8_t>& costs, const core::Pose2& pose);
  void keep_regions_on_route();
  void make_way_for_holder(core::Nanoseconds now, const core::Pose2& pose,
                           std::string_view region_id);
  bool queued_for_my_region(const std::string& other) const;
  void command(core::Nanoseconds now, const core::Twist2& twist);

  RobotNodeOptions options_;
  firmware_if::WheelModuleDriver& driver_;
  comm::RobotPort& port_;
  RobotInbox& inbox_;
  control::DriveController controller_;
  std::unique_ptr<localization::Amcl> amcl_;
  costmap::BuiltCostmap global_;
  costmap::BuiltCostmap local_;
  // Planning thread only (it is also this costmap's compose thread): the static map with
  // keep-outs and inflation, without robots or sensed obstacles. A goal the planner cannot
  // reach on it is unreachable; one it can reach is only blocked for now.
  costmap::BuiltCostmap static_;
  bool static_dirty_ = true;
  core::SeqLock<FleetView> fleet_view_;
  KnownFleet known_fleet_;  ///< feed_fleet()'s writer only: every sample merged by id
  // The region client is shared by the planning thread (pose updates, requests, region
  // state) and, with a listener feed, the /ticket_reply listener: a grant reaches the region
  // layer on the listener thread instead of waiting up to a planning period for the drain.
  // Why a lock and not a hand-over: the client decides which replies count (seq, session,
  // superseded tickets) and its answers change the seqs of the tickets it sends next, so a
  // second copy of that logic in the listener, or a lock-free copy of the client's state,
  // could disagree with it; waking the planning thread instead adds a thread hand-off and
  // waits behind a running plan_cycle() (A* can take tens of ms). The client's calls take
  // microseconds, the lock is held for them plus the ticket writes (keep-last history: a
  // write never blocks on acknowledgements), and neither the control nor the costmap thread
  // ever takes it. Guards: client_, the grant state written to the region layer (so its
  // port keeps one writer at a time), published_grants_, writes of regions_ and
  // region_state_ (the planning thread reads its own writes without it), ticket sends.
  mutable std::mutex client_mutex_;
  std::unique_ptr<traffic::RegionClient> client_;
  std::unique_ptr<ListenerFeed> feed_;
  std::mutex comm_problem_mutex_;  // listener -> planning thread: a problem for status
  std::string comm_problem_;
  planning::GlobalPlanner planner_;
  planning::DwaPlanner dwa_;
  planning::RegionEntryGuard guard_;
  planning::RecoverySupervisor recovery_;
  core::SeqLock<Estimate> estimate_;
  std::mutex initial_pose_mutex_;  // request_initial_pose() callers only: one SeqLock writer
  std::uint64_t initial_pose_requests_ = 0;         // under initial_pose_mutex_
  core::SeqLock<InitialPoseRequest> initial_pose_;  // any thread -> localization thread
  std::uint64_t initial_pose_taken_ = 0;            // localization thread
  core::SeqLock<FleetDiscs> fleet_discs_;  // comm or planning thread -> localization thread
  core::SeqLock<localization::LocalizationHealth> health_;             // localization -> any thread
  std::array<localization::RobotDisc, kMaxFleetDiscs> disc_buffer_{};  // localization thread
  costmap::LaserScan scan_buffer_;  // localization thread: reused, so on_scan does not allocate

  // Planning thread state.
  const planning::DwaParamsWatcher* dwa_source_ = nullptr;
  std::uint64_t dwa_seen_ = 0;
  config::DwaConfig dwa_live_{};
  Mission mission_;
  std::size_t step_ = 0;
  bool step_started_ = false;
  core::Nanoseconds dwell_until_{0};
  planning::GlobalPlan plan_;
  planning::GlobalPlan static_plan_;  ///< the static route check's plan
  planning::GlobalPlan probe_plan_;   ///< live_route_open()'s scratch plan
  core::Nanoseconds next_yield_check_{0};
  bool plan_on_static_ = false;  ///< plan_ is static_plan_: robots block the live route
  bool have_plan_ = false;
  std::size_t plan_cursor_ = 0;
  bool was_held_back_ = false;  ///< the entry guard held the robot before a region last cycle
  std::vector<core::Pose2> local_path_;
  std::vector<core::Pose2> rear_path_;
  std::vector<core::Region> regions_;
  std::vector<planning::RegionView> region_views_;
  std::optional<core::Grid<std::uint16_t>> lanes_;
  std::vector<traffic::RegionStatus> region_state_;
  std::optional<costmap::GrantState> published_grants_;  ///< the last grants the layer got
  std::vector<std::string> pending_region_requests_;
  std::optional<planning::PlanStatus> replan_result_;
  core::Nanoseconds next_plan_try_{0};
  core::Nanoseconds step_deadline_{0};  ///< 0: none (planning.goal_timeout_s)
  bool goal_unreachable_ = false;       ///< the last plan failed on the static costmap too
  /// Making way for another robot in a mutual block: drive to a passing place, hold there.
  struct Yield {
    core::Pose2 spot{};
    std::string other;
    core::Pose2 other_pose{};  ///< where it stood when this robot started to make way
    core::Nanoseconds since{0};
    bool arrived = false;
    /// Making way for the holder of the region this robot waits for: its request is kept.
    std::string keep_region;
  };
  std::optional<Yield> yield_;
  std::array<planning::Occupant, FleetView::kMax> occupants_{};  ///< make_plan(): the fleet
  bool yield_requested_ = false;
  std::optional<core::Pose2> idle_home_;  ///< idle, making way: where it stood
  MissionStep idle_step_;                 ///< idle, making way: the go-to back to idle_home_
  std::string idle_facing_;               ///< idle: the robot that stopped near this one
  std::unordered_map<std::string, core::Nanoseconds> last_moved_;  ///< note_fleet_motion()
  core::Nanoseconds idle_facing_since_{0};
  std::string holder_facing_;  ///< held back: the stopped holder of that region near this robot
  core::Nanoseconds holder_facing_since_{0};
  std::vector<std::uint8_t> yield_seen_;  ///< passing-place search scratch
  std::vector<std::uint32_t> yield_queue_;
  core::Nanoseconds last_pose_publish_{std::numeric_limits<std::int64_t>::min()};
  NodeState state_ = NodeState::idle;
  std::string waiting_for_;
  std::string blocked_by_;              ///< the robot waited for, as waiting_state() last found it
  core::Nanoseconds blocked_since_{0};  ///< since when, without a break
  core::Nanoseconds blocked_last_seen_{0};  ///< the last waiting_state() call
  std::size_t failed_steps_ = 0;
  std::string last_problem_;
  planning::DwaStatus last_dwa_ = planning::DwaStatus::ok;
  mutable std::mutex status_mutex_;  // status() copies strings; never taken by control/costmap
  RobotStatus published_status_;
};

}  // namespace amr::robot
