#pragma once

#include <memory>
#include <string>

#include "amr/comm/ports.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/core/result.hpp"

namespace amr::comm {

/// The traffic server's port over Fast DDS (participant from `config`'s transport profile).
/// `own_ticket_replies` (traffic.yaml ticket_reply_per_robot): each watched robot also gets a
/// `/<robot>/ticket_reply` writer; off, none is made (each costs ~200 kB of history).
core::Result<std::unique_ptr<ServerPort>> make_dds_server_port(
    const config::CommConfig& config, const std::string& name = "amr_traffic_server",
    bool own_ticket_replies = false);

/// A robot's port over Fast DDS; `robot_id` names its `/<robot_id>/pose` topic.
core::Result<std::unique_ptr<RobotPort>> make_dds_robot_port(const config::CommConfig& config,
                                                             const std::string& robot_id);

/// A read-only observer of the server's topics over Fast DDS (participant named `name`).
core::Result<std::unique_ptr<SitePort>> make_dds_site_port(const config::CommConfig& config,
                                                           const std::string& name);

}  // namespace amr::comm
