#pragma once

#include <memory>
#include <string>

#include "amr/comm/ports.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/core/result.hpp"

namespace amr::comm {

/// The traffic server's port over Fast DDS (participant from `config`'s transport profile).
core::Result<std::unique_ptr<ServerPort>> make_dds_server_port(
    const config::CommConfig& config, const std::string& name = "amr_traffic_server");

/// A robot's port over Fast DDS; `robot_id` names its `/<robot_id>/pose` topic.
core::Result<std::unique_ptr<RobotPort>> make_dds_robot_port(const config::CommConfig& config,
                                                             const std::string& robot_id);

}  // namespace amr::comm
