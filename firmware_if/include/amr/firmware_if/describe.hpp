#pragma once

#include <string>

#include "amr/hal/can_frame.hpp"

namespace amr::firmware_if {

/// One line in words for a frame of the wheel-module protocol (DESIGN.md's PDO layout), e.g.
/// "SDO request node 2: download 0x1017:00 = 100 (2 bytes)". Malformed frames are described
/// as such ("TPDO1 node 1: malformed (wrong data length)"). For tools; allocates.
std::string describe(const hal::CanFrame& frame);

/// candump notation: "602#2B17100064000000".
std::string to_candump(const hal::CanFrame& frame);

}  // namespace amr::firmware_if
