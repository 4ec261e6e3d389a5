#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "amr/comm/ports.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/traffic/region_arbiter.hpp"

namespace amr::dashboard {

/// Something an operator wants in the event list, with its wall-clock time.
struct SiteEvent {
  std::int64_t t_ns = 0;  ///< [ns] CLOCK_REALTIME when the dashboard saw it
  std::string kind;  ///< grant, release, queued, lost, back, fault, fault_cleared, server_lost, ...
  std::string robot;
  std::string region;
  std::string text;
};

/// One robot as the dashboard knows it: the server's relay, the robot's own status and plan.
struct RobotView {
  comm::RobotPoseSample pose;  ///< from /multi_robot
  bool alive = true;
  std::int64_t pose_rx_ns = 0;  ///< [ns] CLOCK_REALTIME when this pose reached the dashboard
  std::optional<comm::RobotStatusSample> status;
  std::vector<core::Pose2> plan;
};

/// The site as a browser sees it, fed from Fast DDS listener threads, read by HTTP threads.
///
/// Inputs replace what they carry (the server's topics are whole states) and derive the event
/// list from the differences: a holder that changed is a release and a grant, a robot whose
/// liveliness lapsed is lost, a status whose faults changed is a fault. One mutex guards all;
/// the JSON is built under it and cached per change, so many browsers cost one build.
class SiteView {
 public:
  using WallClock = std::function<std::int64_t()>;
  /// `wall_ns`: CLOCK_REALTIME in ns (tests pass their own).
  explicit SiteView(WallClock wall_ns = {});

  void set_map(const comm::Grid8Sample& map);
  void set_keepout(const comm::Grid8Sample& mask);
  void set_lanes(const comm::Grid16Sample& mask);
  void set_regions(const comm::RegionsSample& regions);
  /// `/multi_robot`: every robot the server knows (entries merged by id).
  void on_fleet(const std::vector<comm::FleetEntry>& fleet);
  void on_region_state(const std::vector<traffic::RegionStatus>& states);
  void on_status(const comm::RobotStatusSample& status);
  void on_plan(const comm::PlanSample& plan);
  void on_server_presence(bool present);
  /// Shown on the page (and whether it offers the action buttons).
  void set_operator_actions(bool on);

  /// Changes so far (any input that changes what the page shows).
  std::uint64_t seq() const;
  /// Waits until seq() > `seen` or `timeout`; true when it changed.
  bool wait_change(std::uint64_t seen, std::chrono::milliseconds timeout) const;
  /// GET /api/site: map, masks (base64 cells), lane arrows, regions, site_version.
  std::string site_json() const;
  /// The live message: robots, region states, events, seq, site_version, sent_ns (when it
  /// was built); `seq` (optional) gets the seq it shows, read under the same lock.
  std::string live_json(std::uint64_t* seq = nullptr) const;

  std::vector<std::string> robot_ids() const;
  std::optional<RobotView> robot(const std::string& id) const;
  /// A region's state; a defined region nobody holds is free (holder "").
  std::optional<traffic::RegionStatus> region(const std::string& id) const;
  std::vector<SiteEvent> events() const;

  /// [events] the newest kept (and sent).
  static constexpr std::size_t kMaxEvents = 200;

 private:
  void add_event(std::string kind, std::string robot, std::string region, std::string text);
  void changed_live();
  void changed_site();

  WallClock wall_ns_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::uint64_t seq_ = 0;
  std::uint64_t site_version_ = 0;
  bool operator_actions_ = false;
  std::optional<comm::Grid8Sample> map_;
  std::optional<comm::Grid8Sample> keepout_;
  std::optional<comm::Grid16Sample> lanes_;
  std::vector<core::Region> regions_;
  std::map<std::string, RobotView> robots_;
  std::map<std::string, traffic::RegionStatus> states_;
  std::optional<bool> server_present_;
  std::deque<SiteEvent> events_;
  mutable std::string site_cache_;
  mutable std::uint64_t site_cache_version_ = ~0ULL;
  mutable std::string live_cache_;
  mutable std::uint64_t live_cache_seq_ = ~0ULL;
};

}  // namespace amr::dashboard
