#include "amr/control/odometry.hpp"

#include <cmath>

#include "amr/core/angles.hpp"

namespace amr::control {

core::Pose2 integrate_arc(const core::Pose2& start, double left_m, double right_m,
                          double track_m) noexcept {
  const double distance = 0.5 * (left_m + right_m);
  const double dtheta = (right_m - left_m) / track_m;
  double dx = 0.0;
  double dy = 0.0;
  if (std::abs(dtheta) < 1e-9) {
    // Second-order series of the arc avoids dividing by a vanishing angle.
    dx = distance * (1.0 - dtheta * dtheta / 6.0);
    dy = distance * dtheta / 2.0;
  } else {
    const double radius = distance / dtheta;
    dx = radius * std::sin(dtheta);
    dy = radius * (1.0 - std::cos(dtheta));
  }
  const double c = std::cos(start.yaw);
  const double s = std::sin(start.yaw);
  return {start.x + c * dx - s * dy, start.y + s * dx + c * dy,
          core::normalize_angle(start.yaw + dtheta)};
}

Odometry::Odometry(const DiffDrive& drive, double wheel_variance_per_m)
    : drive_(drive), wheel_variance_per_m_(wheel_variance_per_m) {}

void Odometry::reset(const core::Pose2& pose, std::int32_t left_counts,
                     std::int32_t right_counts) noexcept {
  state_ = OdometryState{};
  state_.pose = pose;
  last_left_ = left_counts;
  last_right_ = right_counts;
  have_reference_ = true;
}

void Odometry::update(std::int32_t left_counts, std::int32_t right_counts, double dt_s) noexcept {
  if (!have_reference_) {
    reset(state_.pose, left_counts, right_counts);
    return;
  }
  const auto& wheels = drive_.config();
  const double left_sign = wheels.left_inverted ? -1.0 : 1.0;
  const double right_sign = wheels.right_inverted ? -1.0 : 1.0;
  const double left_m = left_sign * wheels.radius_m *
                        drive_.counts_to_wheel_rad(counter_delta(left_counts, last_left_));
  const double right_m = right_sign * wheels.radius_m *
                         drive_.counts_to_wheel_rad(counter_delta(right_counts, last_right_));
  last_left_ = left_counts;
  last_right_ = right_counts;

  const core::Pose2 before = state_.pose;
  state_.pose = integrate_arc(before, left_m, right_m, wheels.track_width_m);
  if (dt_s > 0.0) {
    state_.velocity = {0.5 * (left_m + right_m) / dt_s,
                       (right_m - left_m) / (wheels.track_width_m * dt_s)};
  }

  // Covariance: P' = F P F^T + G Q G^T with F = d pose'/d pose, G = d pose'/d (left, right)
  // (mid-point heading approximation of the arc), Q = diag(k|l|, k|r|).
  const double distance = 0.5 * (left_m + right_m);
  const double heading = before.yaw + 0.5 * (right_m - left_m) / wheels.track_width_m;
  const double c = std::cos(heading);
  const double s = std::sin(heading);
  const double f02 = -distance * s;
  const double f12 = distance * c;
  const double b = wheels.track_width_m;
  const double g[3][2] = {{0.5 * c + distance * s / (2 * b), 0.5 * c - distance * s / (2 * b)},
                          {0.5 * s - distance * c / (2 * b), 0.5 * s + distance * c / (2 * b)},
                          {-1.0 / b, 1.0 / b}};
  const double q[2] = {wheel_variance_per_m_ * std::abs(left_m),
                       wheel_variance_per_m_ * std::abs(right_m)};
  const auto& p = state_.covariance;
  const double f[3][3] = {{1, 0, f02}, {0, 1, f12}, {0, 0, 1}};
  std::array<double, 9> fp{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double sum = 0.0;
      for (int k = 0; k < 3; ++k) {
        sum += f[i][k] * p[static_cast<std::size_t>(k * 3 + j)];
      }
      fp[static_cast<std::size_t>(i * 3 + j)] = sum;
    }
  }
  std::array<double, 9> next{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double sum = 0.0;
      for (int k = 0; k < 3; ++k) {
        sum += fp[static_cast<std::size_t>(i * 3 + k)] * f[j][k];
      }
      sum += g[i][0] * q[0] * g[j][0] + g[i][1] * q[1] * g[j][1];
      next[static_cast<std::size_t>(i * 3 + j)] = sum;
    }
  }
  state_.covariance = next;
  ++state_.updates;
}

}  // namespace amr::control
