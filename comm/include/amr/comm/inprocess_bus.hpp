#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "amr/comm/ports.hpp"
#include "amr/core/result.hpp"

namespace amr::comm {

/// The same ports as Fast DDS, inside one process, for the lockstep simulator and tests.
///
/// Semantics follow the DDS QoS table: map, masks, regions and region_state are latched
/// (transient-local, keep-last 1: a port that starts late gets the newest at once); poses,
/// tickets and replies go to whoever listens now. Every message is converted to its wire type
/// and back, so validation and rejections are those of the DDS ports. Nothing is delivered
/// until pump(), which hands out messages one at a time in the order they were sent
/// (deterministic); handlers may send more, and pump() delivers those too.
/// Liveliness: a robot is alive from its first pose until its port is destroyed or
/// set_robot_alive(id, false).
class InProcessBus {
 public:
  InProcessBus();
  ~InProcessBus();
  InProcessBus(const InProcessBus&) = delete;
  InProcessBus& operator=(const InProcessBus&) = delete;

  /// At most one server port exists at a time (a second one fails with state_error).
  core::Result<std::unique_ptr<ServerPort>> make_server_port();
  /// At most one port per robot id.
  core::Result<std::unique_ptr<RobotPort>> make_robot_port(const std::string& robot_id);
  /// Delivers queued messages until none is left; returns how many were delivered.
  std::size_t pump();
  /// Simulates a robot whose process hangs (false) or recovers (true).
  void set_robot_alive(const std::string& robot_id, bool alive);

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace amr::comm
