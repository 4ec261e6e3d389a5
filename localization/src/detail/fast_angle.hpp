#pragma once

#include "amr/core/angles.hpp"

namespace amr::localization::detail {

/// normalize_angle() for angles already within a turn or two of (-pi, pi], as particle
/// headings after one motion step are: two compares instead of remainder() (a libm call that
/// showed up at 5 % of an update). Falls back to core for anything further out.
inline double wrap_angle(double a) noexcept {
  if (a > core::kPi) {
    a -= core::kTwoPi;
  } else if (a <= -core::kPi) {
    a += core::kTwoPi;
  }
  if (a > core::kPi || a <= -core::kPi) {
    return core::normalize_angle(a);
  }
  return a;
}

}  // namespace amr::localization::detail
