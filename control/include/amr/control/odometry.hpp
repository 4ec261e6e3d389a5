#pragma once

#include <array>
#include <cstdint>

#include "amr/control/diff_drive.hpp"
#include "amr/core/pose.hpp"

namespace amr::control {

/// Odometry state: pose in the odom frame, body velocity estimate and pose covariance.
struct OdometryState {
  core::Pose2 pose{};
  core::Twist2 velocity{};
  /// Row-major 3x3 covariance of (x [m], y [m], yaw [rad]).
  std::array<double, 9> covariance{};
  std::uint64_t updates = 0;
};

/// Dead reckoning from the SYNC-aligned encoder positions of both wheels.
///
/// Each update integrates the exact arc of a constant-twist motion between two samples, so a
/// circle stays a circle at any sample rate. Encoder positions are 32-bit counters: the delta
/// is taken modulo 2^32, so wrap-around is invisible. The covariance grows with the travelled
/// wheel distances (a per-wheel variance proportional to |distance|, propagated through the
/// motion Jacobians). Real-time safe: no allocation, no lock.
class Odometry {
 public:
  /// `wheel_variance_per_m` [m^2 / m]: variance of a wheel's travel per metre travelled.
  explicit Odometry(const DiffDrive& drive, double wheel_variance_per_m = 1e-4);

  /// Starts from `pose` with the given encoder readings as the reference.
  void reset(const core::Pose2& pose, std::int32_t left_counts, std::int32_t right_counts) noexcept;
  /// Integrates a new pair of encoder readings taken `dt_s` after the previous pair.
  /// The first call after construction only sets the reference.
  void update(std::int32_t left_counts, std::int32_t right_counts, double dt_s) noexcept;

  const OdometryState& state() const noexcept { return state_; }

 private:
  DiffDrive drive_;
  double wheel_variance_per_m_;
  bool have_reference_ = false;
  std::int32_t last_left_ = 0;
  std::int32_t last_right_ = 0;
  OdometryState state_{};
};

/// Exact integration of a planar motion with wheel travels `left_m` / `right_m` over a track
/// of `track_m`: straight line when they are equal, a circular arc otherwise.
core::Pose2 integrate_arc(const core::Pose2& start, double left_m, double right_m,
                          double track_m) noexcept;

/// counts_now - counts_before as a signed difference modulo 2^32 (encoder wrap-around).
constexpr std::int32_t counter_delta(std::int32_t now, std::int32_t before) noexcept {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(now) -
                                   static_cast<std::uint32_t>(before));
}

}  // namespace amr::control
