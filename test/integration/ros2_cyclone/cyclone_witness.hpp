#pragma once
// A second DDS implementation on the ROS 2 face, as a ROS 2 node on rmw_cyclonedds sees it:
// Eclipse Cyclone DDS (Debian's cyclonedds-dev), the ROS 2 messages compiled by Cyclone's idlc
// from the witness IDL of test/integration/ros2/idl (written from the public .msg files),
// XCDR1 data representation as rmw_cyclonedds asks for, and config/ros2/cyclonedds_local.xml
// for discovery on 127.0.0.1. Nothing of the product is linked: what matches here matches
// because the wire format is ROS 2's.
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace amr::test::cyclone {

struct GridSeen {
  std::string frame_id;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  float resolution = 0.0F;
  double origin_x = 0.0;
  double origin_y = 0.0;
  std::int64_t stamp_ns = 0;
  std::vector<std::int8_t> data;
};

struct OdomSeen {
  std::string frame_id;
  std::string child_frame_id;
  double x = 0.0;
  double y = 0.0;
  double qz = 0.0;
  double qw = 1.0;
  double vx = 0.0;
  std::int64_t stamp_ns = 0;
};

struct TransformSeen {
  std::string parent;
  std::string child;
  double x = 0.0;
  double y = 0.0;
  std::int64_t stamp_ns = 0;
};

struct MarkersSeen {
  std::vector<std::int32_t> actions;  ///< each marker's action, in order
  std::vector<std::string> texts;     ///< the non-empty texts
  std::size_t line_strips = 0;
};

/// One Cyclone DDS participant on `domain`; readers are made on first use and kept, so a
/// volatile topic (odom, tf) collects from then on.
class Witness {
 public:
  /// `config_file`: the Cyclone XML (CYCLONEDDS_URI) to use. Throws std::runtime_error when
  /// Cyclone refuses to create the participant.
  Witness(int domain, const std::string& config_file);
  ~Witness();
  Witness(const Witness&) = delete;
  Witness& operator=(const Witness&) = delete;

  /// The newest OccupancyGrid on `topic` (DDS name, "rt/map"), waiting up to `timeout`.
  std::optional<GridSeen> grid(const std::string& topic, std::chrono::milliseconds timeout);
  std::optional<MarkersSeen> markers(const std::string& topic, std::chrono::milliseconds timeout);
  std::optional<OdomSeen> odom(const std::string& topic, std::chrono::milliseconds timeout);
  /// Every transform on /tf seen within `timeout` (or until both `parents` x `children` of one
  /// robot were seen at least once: returns early then).
  std::vector<TransformSeen> transforms(std::chrono::milliseconds timeout,
                                        const std::vector<std::string>& wanted_children);
  /// geometry_msgs/PoseStamped on `topic` (reliable, volatile, as rviz2's tool writes it),
  /// once a reader has matched (up to `timeout`). False when none matched.
  bool send_goal(const std::string& topic, const std::string& frame_id, double x, double y,
                 double yaw, std::chrono::milliseconds timeout);

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace amr::test::cyclone
