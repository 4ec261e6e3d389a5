#pragma once

#include <cstddef>
#include <vector>

#include "amr/comm/ports.hpp"
#include "amr/core/result.hpp"
#include "amr/msg/amr_msgs.h"

namespace amr::comm {

/// [cells] the largest grid accepted from the wire (10000 x 10000); larger is "oversized".
inline constexpr std::size_t kMaxGridCells = 100'000'000;

// Converters between wire messages and core / traffic types. The from_msg direction
// validates (non-finite numbers, sizes that disagree, invalid ids, out-of-range enums) and
// returns an invalid_argument error whose message names the field; the to_msg direction
// validates the same way so nothing invalid is ever sent.

core::Result<msg::RobotPose> to_msg(const RobotPoseSample& pose);
core::Result<RobotPoseSample> from_msg(const msg::RobotPose& msg);

core::Result<msg::Grid8> to_msg(const Grid8Sample& grid);
core::Result<Grid8Sample> from_msg(const msg::Grid8& msg);
core::Result<msg::Grid16> to_msg(const Grid16Sample& grid);
/// Lane cells must be 0..35999 or 65535 (no lane).
core::Result<Grid16Sample> from_msg(const msg::Grid16& msg);

core::Result<msg::RegionList> to_msg(const RegionsSample& regions);
core::Result<RegionsSample> from_msg(const msg::RegionList& msg);

core::Result<msg::MultiRobot> to_msg(const std::vector<FleetEntry>& fleet, std::int64_t stamp_ns);
core::Result<std::vector<FleetEntry>> from_msg(const msg::MultiRobot& msg);

core::Result<msg::Ticket> to_msg(const traffic::Ticket& ticket);
core::Result<traffic::Ticket> from_msg(const msg::Ticket& msg);

core::Result<msg::TicketReply> to_msg(const traffic::TicketReply& reply);
core::Result<traffic::TicketReply> from_msg(const msg::TicketReply& msg);

core::Result<msg::RegionStateList> to_msg(const std::vector<traffic::RegionStatus>& states,
                                          std::int64_t stamp_ns);
core::Result<std::vector<traffic::RegionStatus>> from_msg(const msg::RegionStateList& msg);

}  // namespace amr::comm
