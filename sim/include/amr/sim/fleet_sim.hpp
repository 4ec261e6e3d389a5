#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amr/comm/ports.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/core/clock.hpp"
#include "amr/core/result.hpp"
#include "amr/sim/metrics.hpp"
#include "amr/sim/scenario.hpp"
#include "amr/sim/world.hpp"

namespace amr::sim {

/// How robots and the traffic server talk in a run: the in-process bus (lockstep,
/// deterministic) or real Fast DDS participants. The composition root (`amr sim`) builds it,
/// with the real traffic server node on its server side.
class SimTransport {
 public:
  virtual ~SimTransport() = default;
  virtual core::Result<std::unique_ptr<comm::RobotPort>> make_robot_port(
      const std::string& robot_id) = 0;
  /// Moves messages and runs the server's event handling and tick (every 10 ms of sim time).
  virtual void exchange() = 0;
  /// True when messages travel on their own (DDS): the run is paced against the wall clock.
  virtual bool realtime() const noexcept = 0;
  /// The robot's operator side (status and plan out, as amrd sends them), or null: none
  /// (lockstep keeps its step order and metrics untouched).
  virtual core::Result<std::unique_ptr<comm::DaemonPort>> make_daemon_port(
      const std::string& /*robot_id*/) {
    return std::unique_ptr<comm::DaemonPort>{};
  }
};

struct FleetSimOptions {
  std::filesystem::path out_dir;  ///< metrics.json, final.png, costmap_*.png, run.avi
  double speed = 1.0;             ///< realtime transports: sim seconds per wall second
  std::optional<std::filesystem::path> dwa_params;  ///< dwa.yaml replacing each robot's dwa:
  bool pictures = true;
  bool video = true;
  std::vector<double> snapshot_times_s{5.0, 15.0, 30.0};  ///< per-robot costmap pictures
  std::function<void(const std::string& line)> progress;  ///< one status line now and then
  std::optional<std::filesystem::path> trace;             ///< RunTrace file (`amr sim --trace`)
};

/// Runs a scenario to its end (every robot's plan finished) or its time limit and writes the
/// outputs. Errors (a robot config that does not load, a port that does not start, maps that
/// never arrive) name what failed.
core::Result<Metrics> run_fleet_sim(const Scenario& scenario, const World& world,
                                    SimTransport& transport, core::SimClock& clock,
                                    const FleetSimOptions& options);

}  // namespace amr::sim
