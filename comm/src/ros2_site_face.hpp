#pragma once
// The traffic server's ROS 2 face (comm.ros2, DESIGN.md "ROS 2 face"): on the server's own
// participant, the site's data in ROS 2 types on ROS 2 names, so rviz2 and Nav2 read it with
// no bridge:
//   <ns>/map                  nav_msgs/OccupancyGrid, values as map_server publishes them
//   <ns>/keepout_filter_mask  OccupancyGrid for Nav2's KeepoutFilter (+ _info, type 0)
//   <ns>/lane_filter_mask     OccupancyGrid of lane directions (+ _info, type 100)
//   <ns>/traffic/regions      visualization_msgs/MarkerArray of the regions and their state
// All reliable and transient local, so a late rviz2 gets the newest of each at once.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "amr/comm/participant.hpp"
#include "amr/comm/ports.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/config/ros2_config.hpp"
#include "amr/msg/ros2_msgsPubSubTypes.h"

namespace amr::comm {

class Ros2SiteFace {
 public:
  /// The face's writers on `participant`; `ros2` gives the namespace (the server's: no
  /// {robot} in it) and the map frame.
  static core::Result<std::unique_ptr<Ros2SiteFace>> create(
      std::shared_ptr<Participant> participant, const config::Ros2Config& ros2);

  core::Status publish_map(const Grid8Sample& map);
  /// The prohibition mask as the keep-out mask; its filter info goes out with the first one.
  core::Status publish_keepout_mask(const Grid8Sample& mask);
  /// The lane mask; its filter info goes out with the first one.
  core::Status publish_lane_mask(const Grid16Sample& mask);
  /// New region definitions: the markers are redrawn with the newest state.
  core::Status publish_regions(const RegionsSample& regions);
  /// New region state: the markers are redrawn when it differs from the one drawn. Before
  /// any regions it is kept for them (there is nothing to draw).
  core::Status publish_region_state(const std::vector<traffic::RegionStatus>& states);

 private:
  template <class M, class P>
  using WriterPtr = std::unique_ptr<Writer<M, P>>;
  using GridWriter =
      WriterPtr<nav_msgs::msg::dds_::OccupancyGrid_, nav_msgs::msg::dds_::OccupancyGrid_PubSubType>;
  using InfoWriter = WriterPtr<nav2_msgs::msg::dds_::CostmapFilterInfo_,
                               nav2_msgs::msg::dds_::CostmapFilterInfo_PubSubType>;
  using MarkerWriter = WriterPtr<visualization_msgs::msg::dds_::MarkerArray_,
                                 visualization_msgs::msg::dds_::MarkerArray_PubSubType>;

  Ros2SiteFace() = default;
  /// Redraws the markers (mutex_ held).
  core::Status publish_markers();

  std::string ns_;  ///< the ROS 2 namespace as ros_name() takes it ("" = the root)
  std::string map_frame_;
  std::string keepout_mask_name_;  ///< ROS 2 name the keep-out info points to
  std::string lane_mask_name_;
  GridWriter map_;
  GridWriter keepout_mask_;
  InfoWriter keepout_info_;
  GridWriter lane_mask_;
  InfoWriter lane_info_;
  MarkerWriter regions_;

  std::mutex mutex_;  ///< the server may publish maps and region state from different threads
  bool keepout_info_sent_ = false;
  bool lane_info_sent_ = false;
  std::optional<std::vector<core::Region>> region_defs_;
  std::vector<traffic::RegionStatus> states_;
  /// The state drawn last; nullopt until the first drawing and after new definitions.
  std::optional<std::vector<traffic::RegionStatus>> drawn_states_;
};

/// The face when `config.ros2.enabled`, else null: then nothing of it exists.
core::Result<std::unique_ptr<Ros2SiteFace>> make_site_face(std::shared_ptr<Participant> participant,
                                                           const config::CommConfig& config);

/// Our own topic is written first (robots depend on it), then the face's when there is one.
/// A sample our own converter refused (bad geometry, bad regions) or could not write is not
/// shown to ROS 2 tools either: they see what the robots got.
template <class Sample>
core::Status also_face(core::Status own, const std::unique_ptr<Ros2SiteFace>& face,
                       core::Status (Ros2SiteFace::*publish)(const Sample&), const Sample& sample) {
  if (!face || !own) {
    return own;
  }
  return ((*face).*publish)(sample);
}

}  // namespace amr::comm
