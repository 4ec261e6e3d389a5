#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "amr/comm/ports.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/core/result.hpp"

// One emulated robot of `amr fleet-load`: a DDS participant of its own (as a real robot's
// amrd), publishing its pose and sending reserve / release tickets like a robot's region
// client, and measuring what comes back.
namespace amr::tools::fleet_load {

/// What one robot measured; merged over the fleet by the run.
struct RobotFigures {
  std::vector<double> ticket_rtt_ms;  ///< ticket write -> its first reply
  std::vector<double> ticket_out_ms;  ///< ticket write -> the server's write of that reply
  std::vector<double> relay_ms;       ///< another robot's pose write -> read from /multi_robot
  std::uint64_t bytes_received = 0;   ///< payload (CDR) bytes of /multi_robot, replies, state
  std::uint64_t fleet_bytes = 0;      ///< of those: fleet lists (/multi_robot, /<robot>/fleet)
  std::uint64_t reply_bytes = 0;      ///< of those: ticket replies (/ticket_reply, own topic)
  std::uint64_t state_bytes = 0;      ///< of those: /region_state
  std::uint64_t fleet_lists = 0;      ///< fleet lists read (/multi_robot and /<robot>/fleet)
  std::uint64_t tickets_sent = 0;
  std::uint64_t tickets_unanswered = 0;
  /// Other robots whose newest relayed pose was older than 1 s at the end of the run.
  std::uint64_t stale_robots = 0;
};

class LoadRobot {
 public:
  /// `index` places the robot (on a 2 m grid) and picks its regions; `regions` are the ids
  /// it reserves in turn. Creating the port creates the participant (start-up).
  static core::Result<std::unique_ptr<LoadRobot>> create(const config::CommConfig& comm,
                                                         std::string id, int index,
                                                         std::vector<std::string> regions,
                                                         std::uint64_t session,
                                                         double near_m = 0.0);
  /// Deletes the port (and with it the listeners) before the state they write.
  ~LoadRobot();
  LoadRobot(const LoadRobot&) = delete;
  LoadRobot& operator=(const LoadRobot&) = delete;

  const std::string& id() const noexcept { return id_; }
  /// One list (/multi_robot) held every robot alive, and the server is there.
  bool sees_whole_fleet(std::size_t fleet_size) const;
  /// The most alive robots one list this robot read held.
  std::size_t alive_seen() const;
  /// Writes the pose at `t_s` (a slow circle round the robot's home), stamped now.
  core::Status publish_pose(double t_s);
  /// Reserves the next region (held `hold_s`, then released on a later call).
  core::Status tick_tickets(double t_s, double tickets_per_s, double hold_s);
  /// From now on figures count (warm-up is over).
  void start_measuring();
  /// Stops counting and returns the figures; a robot whose newest relayed pose is older than
  /// `stale_after_ns` at `now_ns` is stale.
  RobotFigures finish(std::int64_t now_ns, std::int64_t stale_after_ns);

 private:
  LoadRobot(std::string id, int index, std::vector<std::string> regions, std::uint64_t session,
            std::uint64_t salt, double near_m);
  core::Status start(std::unique_ptr<comm::RobotPort> port);
  void on_multi_robot(const std::vector<comm::FleetEntry>& fleet);
  void on_reply(const traffic::TicketReply& reply);
  void on_region_state(const std::vector<traffic::RegionStatus>& states);
  core::Status send(traffic::TicketAction action, const std::string& region);
  void keep_sample(std::vector<double>& samples, double value);

  const std::string id_;
  const int index_;
  const std::vector<std::string> regions_;
  const std::uint64_t session_;
  /// > 0 (the server's relay_radius_m): relay latency only of robots this near, less 0.5 m
  /// (the ones the server sends at once; the rest come with the heartbeat).
  const double near_m_;
  std::unique_ptr<comm::RobotPort> port_;

  // Ticket state: the sending thread only.
  std::uint64_t seq_ = 0;
  std::size_t next_region_ = 0;
  double next_ticket_s_ = 0.0;
  double release_at_s_ = -1.0;
  std::string held_;

  // Shared with the Fast DDS listener threads.
  mutable std::mutex mutex_;
  bool measuring_ = false;
  bool server_seen_ = false;
  std::size_t alive_in_fleet_ = 0;
  std::uint64_t server_epoch_ = 0;
  double own_x_ = 0.0;  ///< where this robot last said it was
  double own_y_ = 0.0;
  std::map<std::string, std::int64_t> newest_stamp_;   ///< other robot -> newest pose stamp
  std::map<std::uint64_t, std::int64_t> outstanding_;  ///< seq -> write time [ns, realtime]
  std::map<std::size_t, std::uint64_t> fleet_bytes_;   ///< CDR size by (entries, id chars)
  RobotFigures figures_;
  std::minstd_rand rng_;
  std::uint64_t relay_seen_ = 0;  ///< relay samples offered (reservoir sampling)
};

/// [ns] CLOCK_REALTIME, the clock of pose stamps.
std::int64_t realtime_ns();

}  // namespace amr::tools::fleet_load
