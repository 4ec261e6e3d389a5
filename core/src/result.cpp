#include "amr/core/result.hpp"

namespace amr::core {

std::string_view to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::invalid_argument:
      return "invalid argument";
    case ErrorCode::out_of_range:
      return "out of range";
    case ErrorCode::parse_error:
      return "parse error";
    case ErrorCode::io_error:
      return "I/O error";
    case ErrorCode::not_supported:
      return "not supported";
    case ErrorCode::timeout:
      return "timeout";
    case ErrorCode::state_error:
      return "state error";
    case ErrorCode::not_found:
      return "not found";
  }
  return "unknown error";
}

}  // namespace amr::core
