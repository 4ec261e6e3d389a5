#include <gtest/gtest.h>

#include "amr/hal/socket_can_bus.hpp"

namespace amr::hal {
namespace {

// On a kernel without AF_CAN (most CI runners) opening must fail with the documented message;
// on a kernel with CAN, an interface that does not exist must be named in the error.
TEST(SocketCanBus, OpenFailsClearly) {
  auto bus = SocketCanBus::open("amrnosuch0");
  ASSERT_FALSE(bus.ok());
  if (bus.error().code == core::ErrorCode::not_supported) {
    EXPECT_NE(bus.error().message.find("AF_CAN not supported by this kernel"), std::string::npos)
        << bus.error().message;
  } else {
    EXPECT_EQ(bus.error().code, core::ErrorCode::not_found) << bus.error().message;
    EXPECT_NE(bus.error().message.find("amrnosuch0"), std::string::npos);
  }
}

TEST(SocketCanBus, RejectsBadInterfaceNames) {
  auto empty = SocketCanBus::open("");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().code, core::ErrorCode::invalid_argument);
  auto too_long = SocketCanBus::open("an_interface_name_that_is_too_long");
  ASSERT_FALSE(too_long.ok());
  EXPECT_EQ(too_long.error().code, core::ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace amr::hal
