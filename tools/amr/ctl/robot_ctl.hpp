#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "amr/comm/robot_ops.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/core/pose.hpp"

namespace amr::tools {

/// `amr ctl goto ROBOT X Y YAW`: sends one goal on /ROBOT/goal and waits for the robot's
/// answer in /ROBOT/status. Prints "ok goal N accepted by ROBOT ..." (exit 0) or
/// "error goal N rejected by ROBOT: reason" / "error no amrd ..." (exit 1).
int ctl_goto(const config::CommConfig& comm, const std::string& robot, const core::Pose2& goal,
             std::chrono::milliseconds timeout);

/// `amr ctl robots ROBOT...`: the newest /ROBOT/status of each, one line per robot. Exit 1
/// when a robot sent none within `timeout`.
int ctl_robots(const config::CommConfig& comm, const std::vector<std::string>& robots,
               std::chrono::milliseconds timeout);

/// One status as `amr ctl robots` prints it.
std::string format_status(const comm::RobotStatusSample& s);

}  // namespace amr::tools
