#include "amr/core/result.hpp"

#include <gtest/gtest.h>

#include <string>

namespace amr::core {
namespace {

Result<int> parse_positive(int x) {
  if (x <= 0) {
    return make_error(ErrorCode::invalid_argument, "expected > 0, got " + std::to_string(x));
  }
  return x;
}

TEST(Result, CarriesAValueOrAnError) {
  const auto good = parse_positive(3);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  const auto bad = parse_positive(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(bad.error().message, "expected > 0, got -1");
  EXPECT_EQ(bad.value_or(42), 42);
}

TEST(Status, DefaultIsSuccess) {
  const Status ok;
  EXPECT_TRUE(ok.ok());
  const Status failed = make_error(ErrorCode::timeout, "boot step 2");
  EXPECT_FALSE(failed.ok());
  EXPECT_EQ(to_string(failed.error().code), "timeout");
}

}  // namespace
}  // namespace amr::core
