#include "ros2_robot_convert.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "field_checks.hpp"
#include "ros2_wire.hpp"

namespace amr::comm::ros2 {

using checks::invalid;
using checks::number;

namespace {

// Rows / columns of x, y and yaw (rot z) in the 6x6 (x, y, z, rot x, rot y, rot z).
constexpr std::array<std::size_t, 3> kPlanarAxes{0, 1, 5};

std::string in_quotes(std::string_view s) {
  std::string out = "\"";
  out.append(s);
  out.append("\"");
  return out;
}

core::Status check_frame(const std::string& got, const std::string& expected, const char* field) {
  if (bare_frame(got) == bare_frame(expected)) {
    return {};
  }
  std::string what = field;
  what.append(": expected frame ");
  what.append(in_quotes(expected));
  what.append(", got ");
  what.append(in_quotes(got));
  return invalid(what);
}

bool finite_pose(const geometry_msgs::msg::dds_::Pose_& p) {
  const auto& q = p.orientation();
  return std::isfinite(p.position().x()) && std::isfinite(p.position().y()) &&
         std::isfinite(p.position().z()) && std::isfinite(q.x()) && std::isfinite(q.y()) &&
         std::isfinite(q.z()) && std::isfinite(q.w());
}

bool zero_quaternion(const geometry_msgs::msg::dds_::Quaternion_& q) {
  return q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w() < 1e-12;
}

geometry_msgs::msg::dds_::Transform_ ros_transform(const core::Pose2& p) {
  geometry_msgs::msg::dds_::Transform_ t;
  t.translation().x(p.x);
  t.translation().y(p.y);
  t.rotation().z(std::sin(p.yaw / 2.0));
  t.rotation().w(std::cos(p.yaw / 2.0));
  return t;
}

}  // namespace

std::array<double, 36> covariance6(const PlanarCovariance& c) {
  std::array<double, 36> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      // Exactly symmetric on the wire: AMCL's sums for (i, j) and (j, i) round differently.
      out[kPlanarAxes[i] * 6 + kPlanarAxes[j]] = 0.5 * (c[i * 3 + j] + c[j * 3 + i]);
    }
  }
  return out;
}

PlanarCovariance covariance3(const std::array<double, 36>& c) {
  PlanarCovariance out{};
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      out[i * 3 + j] = c[kPlanarAxes[i] * 6 + kPlanarAxes[j]];
    }
  }
  return out;
}

std::string_view bare_frame(std::string_view frame) noexcept {
  return !frame.empty() && frame.front() == '/' ? frame.substr(1) : frame;
}

void to_amcl_pose(const AmclPoseSample& in, const std::string& map_frame,
                  geometry_msgs::msg::dds_::PoseWithCovarianceStamped_& out) {
  out.header().stamp(ros_time(in.stamp_ns));
  out.header().frame_id(map_frame);
  out.pose().pose(ros_pose(in.pose));
  out.pose().covariance(covariance6(in.covariance));
}

void to_odometry(const OdometryTfSample& in, const std::string& odom_frame,
                 const std::string& base_frame, nav_msgs::msg::dds_::Odometry_& out) {
  out.header().stamp(ros_time(in.stamp_ns));
  out.header().frame_id(odom_frame);
  out.child_frame_id(base_frame);
  out.pose().pose(ros_pose(in.odom_pose));
  auto& twist = out.twist().twist();
  twist.linear().x(in.twist.v);
  twist.linear().y(0.0);
  twist.angular().z(in.twist.w);
}

void to_tf(const OdometryTfSample& in, const std::string& map_frame, const std::string& odom_frame,
           const std::string& base_frame, tf2_msgs::msg::dds_::TFMessage_& out) {
  auto& transforms = out.transforms();
  transforms.resize(2);
  const auto stamp = ros_time(in.stamp_ns);
  transforms[0].header().stamp(stamp);
  transforms[0].header().frame_id(map_frame);
  transforms[0].child_frame_id(odom_frame);
  transforms[0].transform(ros_transform(in.map_from_odom));
  transforms[1].header().stamp(stamp);
  transforms[1].header().frame_id(odom_frame);
  transforms[1].child_frame_id(base_frame);
  transforms[1].transform(ros_transform(in.odom_pose));
}

core::Result<ScanSample> scan_of(sensor_msgs::msg::dds_::LaserScan_&& in, const core::Pose2& mount,
                                 bool mirrored) {
  if (in.ranges().size() > kMaxScanBeams) {
    std::string what = "scan.ranges: ";
    what.append(std::to_string(in.ranges().size()));
    what.append(" beams, at most ");
    what.append(std::to_string(kMaxScanBeams));
    return invalid(what);
  }
  ScanSample s;
  s.stamp_ns = stamp_of(in.header().stamp());
  s.angle_min_rad = in.angle_min();
  s.angle_increment_rad = in.angle_increment();
  s.range_min_m = in.range_min();
  s.range_max_m = in.range_max();
  s.sensor_pose = mount;
  s.ranges_m = std::move(in.ranges());
  if (mirrored && !s.ranges_m.empty()) {
    const auto last = static_cast<float>(s.ranges_m.size() - 1);
    s.angle_min_rad = -(s.angle_min_rad + last * s.angle_increment_rad);
    std::reverse(s.ranges_m.begin(), s.ranges_m.end());
  }
  if (auto ok = check_scan(s); !ok) {
    return ok.error();
  }
  return s;
}

core::Result<core::Pose2> goal_of(const geometry_msgs::msg::dds_::PoseStamped_& in,
                                  const std::string& map_frame) {
  if (auto ok = check_frame(in.header().frame_id(), map_frame, "goal_pose.header.frame_id"); !ok) {
    return ok.error();
  }
  if (!finite_pose(in.pose()) || zero_quaternion(in.pose().orientation())) {
    return invalid("goal_pose.pose: expected a finite position and a non-zero quaternion");
  }
  return pose_of(in.pose());
}

core::Result<InitialPose> initial_pose_of(
    const geometry_msgs::msg::dds_::PoseWithCovarianceStamped_& in, const std::string& map_frame) {
  if (auto ok = check_frame(in.header().frame_id(), map_frame, "initialpose.header.frame_id");
      !ok) {
    return ok.error();
  }
  if (!finite_pose(in.pose().pose()) || zero_quaternion(in.pose().pose().orientation())) {
    return invalid("initialpose.pose.pose: expected a finite position and a non-zero quaternion");
  }
  PlanarCovariance c = covariance3(in.pose().covariance());
  for (const double v : c) {
    if (!std::isfinite(v)) {
      return invalid("initialpose.pose.covariance: expected finite x, y, yaw entries");
    }
  }
  // Bounded as well as positive: a huge variance would spread AMCL's particles kilometres off
  // the map (and its minors overflow to inf, which no comparison below would catch).
  for (const auto& [i, name, max] : {std::tuple{0, "xx [0]", kMaxInitialVarianceXy},
                                     std::tuple{4, "yy [7]", kMaxInitialVarianceXy},
                                     std::tuple{8, "yaw-yaw [35]", kMaxInitialVarianceYaw}}) {
    const double v = c[static_cast<std::size_t>(i)];
    if (!(v > 0.0) || v > max) {
      std::string what = "initialpose.pose.covariance ";
      what.append(name);
      what.append(": expected a variance in (0, ");
      what.append(number(max));
      what.append("], got ");
      what.append(number(v));
      return invalid(what);
    }
  }
  for (const auto& [a, b] : {std::pair{1, 3}, std::pair{2, 6}, std::pair{5, 7}}) {
    const double mean = 0.5 * (c[static_cast<std::size_t>(a)] + c[static_cast<std::size_t>(b)]);
    c[static_cast<std::size_t>(a)] = mean;
    c[static_cast<std::size_t>(b)] = mean;
  }
  // Positive semi-definite with positive variances: every principal minor >= 0 (a little
  // slack for rounding in the sender's numbers).
  const double m01 = c[0] * c[4] - c[1] * c[1];
  const double m02 = c[0] * c[8] - c[2] * c[2];
  const double m12 = c[4] * c[8] - c[5] * c[5];
  const double det =
      c[0] * m12 - c[1] * (c[1] * c[8] - c[5] * c[2]) + c[2] * (c[1] * c[5] - c[4] * c[2]);
  const double slack = -1e-12 * (c[0] + c[4] + c[8]) * (c[0] + c[4] + c[8]);
  const bool finite_minors =
      std::isfinite(m01) && std::isfinite(m02) && std::isfinite(m12) && std::isfinite(det);
  if (!finite_minors || m01 < slack || m02 < slack || m12 < slack ||
      det < slack * (c[0] + c[4] + c[8])) {
    return invalid(
        "initialpose.pose.covariance: the x, y, yaw block is not positive semi-definite");
  }
  return InitialPose{pose_of(in.pose().pose()), c};
}

void StaticTransforms::add(const tf2_msgs::msg::dds_::TFMessage_& msg) {
  for (const auto& t : msg.transforms()) {
    const auto& tr = t.transform();
    const bool finite = std::isfinite(tr.translation().x()) &&
                        std::isfinite(tr.translation().y()) && std::isfinite(tr.rotation().x()) &&
                        std::isfinite(tr.rotation().y()) && std::isfinite(tr.rotation().z()) &&
                        std::isfinite(tr.rotation().w());
    const std::string_view child = bare_frame(t.child_frame_id());
    const std::string_view parent = bare_frame(t.header().frame_id());
    if (!finite || zero_quaternion(tr.rotation()) || child.empty() || parent.empty() ||
        child == parent || child.size() > kMaxFrameIdLength || parent.size() > kMaxFrameIdLength) {
      continue;
    }
    const std::string key(child);
    auto it = parents_.find(key);
    if (it == parents_.end()) {
      if (parents_.size() >= kMaxFrames) {
        continue;
      }
      it = parents_.emplace(key, Link{}).first;
    }
    it->second.parent = std::string(parent);
    it->second.parent_from_child = {tr.translation().x(), tr.translation().y(),
                                    yaw_of(tr.rotation())};
    // R_zz of the rotation (any length): below 0 the child's z axis points down.
    const auto& q = tr.rotation();
    it->second.flipped = q.w() * q.w() + q.z() * q.z() - q.x() * q.x() - q.y() * q.y() < 0.0;
  }
}

std::optional<core::Pose2> StaticTransforms::pose_in(std::string_view base_frame,
                                                     std::string_view frame) const {
  const auto m = mount_in(base_frame, frame);
  return m ? std::optional<core::Pose2>(m->pose) : std::nullopt;
}

std::optional<StaticTransforms::Mount> StaticTransforms::mount_in(std::string_view base_frame,
                                                                  std::string_view frame) const {
  base_frame = bare_frame(base_frame);
  std::string at(bare_frame(frame));
  Mount m;  // accumulated from the frame up: parent_from_child ∘ ...
  for (int hop = 0; hop <= kMaxHops; ++hop) {
    if (at == base_frame) {
      return m;  // a scan in the base frame itself: mounted at the origin
    }
    const auto it = parents_.find(at);
    if (it == parents_.end() || hop == kMaxHops) {
      return std::nullopt;
    }
    if (it->second.flipped) {
      // Upside down: what lies below this link is mirrored across its x axis in the parent.
      m.pose = {m.pose.x, -m.pose.y, -m.pose.yaw};
      m.mirrored = !m.mirrored;
    }
    m.pose = core::compose(it->second.parent_from_child, m.pose);
    at = it->second.parent;
  }
  return std::nullopt;
}

}  // namespace amr::comm::ros2
