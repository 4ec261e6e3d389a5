#pragma once
// Field checks shared by the operator-side converters: each error names the field and what
// was expected.
#include <cmath>
#include <string>

#include "amr/comm/topics.hpp"
#include "amr/core/result.hpp"

namespace amr::comm::checks {

inline core::Error invalid(const std::string& what) {
  return core::make_error(core::ErrorCode::invalid_argument, what);
}

inline std::string number(double v) {
  return std::isnan(v) ? "nan" : std::to_string(v);
}

inline core::Status finite_field(double v, const char* field) {
  if (!std::isfinite(v)) {
    return invalid(std::string(field) + ": expected a finite number, got " + number(v));
  }
  return {};
}

inline core::Status check_id(const std::string& id, const char* field) {
  if (!valid_robot_id(id)) {
    return invalid(std::string(field) + ": \"" + id +
                   "\" is not a valid robot id ([A-Za-z_][A-Za-z0-9_]*)");
  }
  return {};
}

}  // namespace amr::comm::checks
