#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "amr/firmware_if/wheel_module_driver.hpp"
#include "amr/robot/robot_inbox.hpp"
#include "amr/robot/robot_node.hpp"
#include "amr/robot/robot_threads.hpp"

namespace amr::tools {

/// Step 1 of a clean stop, after RobotThreads::stop_planning(): RobotNode::shutdown() (zero
/// command, release of every region held or asked for), then waits up to `timeout` for the
/// server to answer each release (a `released` reply, or /region_state no longer naming us).
/// Returns the regions whose release was not confirmed.
std::vector<std::string> release_regions(robot::RobotNode& node, robot::RobotInbox& inbox,
                                         const core::Clock& clock,
                                         std::chrono::milliseconds timeout);

/// Step 2: zero velocity until the odometry says the robot stands (at most `timeout`), the
/// control thread joined, then the drives disabled (CiA 402 shutdown) by this thread, now the
/// driver's only user. True when every module left operation enabled.
bool stop_wheels(robot::RobotNode& node, robot::RobotThreads& threads,
                 firmware_if::WheelModuleDriver& driver, const core::Clock& clock,
                 std::chrono::milliseconds timeout);

}  // namespace amr::tools
