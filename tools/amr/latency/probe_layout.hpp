#pragma once
// `amr latency`: the probe layout, the options and what a receiving robot answers.
#include <signal.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <thread>
#include "amr/comm/dds_ports.hpp"
#include "amr/comm/raw_latency.hpp"
#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_runner.hpp"
#include "amr/costmap/fleet_layer.hpp"
#include "amr/costmap/lane_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/costmap/prohibition_layer.hpp"
#include "amr/costmap/region_layer.hpp"
#include "amr/traffic/control_channel.hpp"
#include "amr/traffic/region_client.hpp"

namespace amr::tools::latency {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr std::chrono::seconds kSampleTimeout{3};
constexpr const char* kTxRobot = "amr_lat_tx";
constexpr const char* kRxRobot = "amr_lat_rx";
constexpr const char* kObserver = "amr_lat_obs";  // --robot amrd: sees stamps, sends nothing

constexpr int kSlots = 6;                // probe positions cycled through, 1.4 m apart
constexpr core::Vec2 kParked{0.5, 0.5};  // the receiving robot, outside every region
constexpr int kBlockHalfCells = 5;       // mask block: 10 x 10 cells around the probe
constexpr int kGridCells = 200;          // the 200 x 200 window of the target
constexpr double kResolutionM = 0.05;

enum class Source { pose, mask, lane, grant };

inline std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

inline core::GridGeometry window_geometry() {
  core::GridGeometry g;
  g.width = kGridCells;
  g.height = kGridCells;
  g.resolution_m = kResolutionM;
  return g;
}

/// World position of probe slot `slot` (0..kSlots-1); kSlots = the parking spot.
inline core::Vec2 probe(int slot) {
  if (slot >= kSlots) {
    return {5.0, 8.5};
  }
  return {1.5 + 1.4 * slot, 5.0};
}

/// True when `snapshot` shows probe `lethal` lethal and probe `free` free.
inline bool shows(const costmap::CostmapSnapshot& snapshot, int lethal, int free) {
  const auto& costs = snapshot.costs();
  const auto a = costs.value_at(probe(lethal));
  const auto b = costs.value_at(probe(free));
  return a && b && *a >= core::kInscribedCost && *b < core::kInscribedCost;
}

inline std::string region_id(int slot) {
  return "lat_" + std::to_string(slot);
}

struct Options {
  Source source = Source::pose;
  std::string source_name;
  std::size_t count = 100;
  int domain = 0;
  double interval_ms = 20.0;
  double relay_rate_hz = 10.0;
  double relay_cap_hz = 0.0;
  double compose_rate_hz = config::CostmapConfig{}.max_compose_rate_hz;
  fs::path server;
  bool amrd_robot = false;  ///< --robot amrd
  fs::path amrd;
  int costmap_rt = 0;  ///< --costmap-rt (amrd's costmap.rt_priority)
  std::optional<fs::path> csv;
  std::optional<fs::path> histogram;
  bool json = false;
  double timeout_s = 120.0;
};

/// The receiving robot as the measurements see it.
class RobotSide {
 public:
  virtual ~RobotSide() = default;
  /// Until the snapshot shows probe `lethal` lethal and probe `free` free: the wall time [ns]
  /// it was seen, or -1 after `timeout`.
  virtual std::int64_t wait_for(int lethal, int free, std::chrono::milliseconds timeout) = 0;
  /// When [ns, wall] the robot's listener last handed an input to its layer (0: not seen).
  virtual std::int64_t input_ns() const = 0;
  /// Source stamp [ns, wall] of the newest mask received (-1: none yet).
  virtual std::int64_t last_mask_stamp() const = 0;
};

}  // namespace amr::tools::latency
