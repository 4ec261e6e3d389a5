#include "amr/planning/dwa_window.hpp"

#include <algorithm>
#include <cmath>

namespace amr::planning {

namespace {

/// Highest velocity reachable from v within dt.
double reach_up(double v, double dt, const AxisLimits& l) noexcept {
  if (v >= 0.0) {
    return v + l.acc * dt;
  }
  const double t_zero = -v / l.decel;  // time to brake to zero
  return t_zero >= dt ? v + l.decel * dt : l.acc * (dt - t_zero);
}

/// Lowest velocity reachable from v within dt.
double reach_down(double v, double dt, const AxisLimits& l) noexcept {
  if (v <= 0.0) {
    return v - l.acc * dt;
  }
  const double t_zero = v / l.decel;
  return t_zero >= dt ? v - l.decel * dt : -l.acc * (dt - t_zero);
}

}  // namespace

VelocityRange dynamic_window(double current, double dt_s, const AxisLimits& limits) noexcept {
  const double up = reach_up(current, dt_s, limits);
  const double down = reach_down(current, dt_s, limits);
  if (up < limits.min) {
    return {up, up};
  }
  if (down > limits.max) {
    return {down, down};
  }
  return {std::max(down, limits.min), std::min(up, limits.max)};
}

bool respects_acceleration(double current, double next, double dt_s, const AxisLimits& limits,
                           double tolerance) noexcept {
  const double up = reach_up(current, dt_s, limits);
  const double down = reach_down(current, dt_s, limits);
  const double slack = tolerance * std::max(1.0, std::max(std::abs(up), std::abs(down)));
  return next <= up + slack && next >= down - slack;
}

}  // namespace amr::planning
