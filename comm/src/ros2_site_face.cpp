#include "ros2_site_face.hpp"

#include "ros2_masks.hpp"
#include "ros2_region_markers.hpp"
#include "ros2_wire.hpp"

namespace amr::comm {
namespace {

template <class W>
core::Status make(W& writer, const std::shared_ptr<Participant>& participant, Topic topic,
                  const std::string& ns) {
  using WriterT = typename W::element_type;
  auto w = WriterT::create(participant, topic, ns);
  if (!w) {
    return w.error();
  }
  writer = std::move(*w);
  return {};
}

template <class W, class M>
core::Status write(W& writer, const M& msg, Topic topic, const std::string& ns) {
  if (writer->write(msg)) {
    return {};
  }
  std::string what = "write on ";
  what.append(dds_name(topic, ns)).append(" failed");
  return core::make_error(core::ErrorCode::io_error, what);
}

/// The first failure of two.
core::Status first_error(core::Status a, core::Status b) {
  return a ? b : a;
}

}  // namespace

core::Result<std::unique_ptr<Ros2SiteFace>> Ros2SiteFace::create(
    std::shared_ptr<Participant> participant, const config::Ros2Config& ros2) {
  // The YAML loader refuses {robot} on the server; a config built in code could still have
  // the robot default, which would make names no ROS 2 tool can subscribe to.
  if (ros2.ros_namespace.find('{') != std::string::npos) {
    std::string what = "comm.ros2.namespace: expected no {robot} on the traffic server, got \"";
    what.append(ros2.ros_namespace).append("\"");
    return core::make_error(core::ErrorCode::invalid_argument, what);
  }
  std::unique_ptr<Ros2SiteFace> face(new Ros2SiteFace());
  const std::string ns = namespace_path(ros2.ros_namespace);
  face->ns_ = ns;
  face->map_frame_ = ros2.map_frame;
  face->keepout_mask_name_ = ros_name(Topic::ros_keepout_mask, ns);
  face->lane_mask_name_ = ros_name(Topic::ros_lane_mask, ns);
  for (auto s : {make(face->map_, participant, Topic::ros_map, ns),
                 make(face->keepout_mask_, participant, Topic::ros_keepout_mask, ns),
                 make(face->keepout_info_, participant, Topic::ros_keepout_info, ns),
                 make(face->lane_mask_, participant, Topic::ros_lane_mask, ns),
                 make(face->lane_info_, participant, Topic::ros_lane_info, ns),
                 make(face->regions_, participant, Topic::ros_regions, ns)}) {
    if (!s) {
      return s.error();
    }
  }
  return face;
}

core::Result<std::unique_ptr<Ros2SiteFace>> make_site_face(std::shared_ptr<Participant> participant,
                                                           const config::CommConfig& config) {
  if (!config.ros2.enabled) {
    return std::unique_ptr<Ros2SiteFace>();
  }
  const bool secure = participant->secure();
  auto face = Ros2SiteFace::create(std::move(participant), config.ros2);
  if (!face && secure) {
    // Refused by access control: say what the permissions cover and how to get them.
    std::string what = face.error().message;
    what.append(
        " (DDS Security: the permissions cover the ROS 2 face at the root namespace "
        "only; a keystore made before the face needs `amr keystore init DIR` and "
        "`amr keystore add-server DIR` again, docs/ros2.md)");
    return core::make_error(face.error().code, what);
  }
  return face;
}

core::Status Ros2SiteFace::publish_map(const Grid8Sample& map) {
  const auto m = to_occupancy_grid(map.grid, occupancy_translation(), map_frame_, map.stamp_ns);
  std::lock_guard lock(mutex_);
  return write(map_, m, Topic::ros_map, ns_);
}

core::Status Ros2SiteFace::publish_keepout_mask(const Grid8Sample& mask) {
  const auto m = to_occupancy_grid(mask.grid, keepout_translation(), map_frame_, mask.stamp_ns);
  std::lock_guard lock(mutex_);
  auto s = write(keepout_mask_, m, Topic::ros_keepout_mask, ns_);
  if (!keepout_info_sent_) {
    const auto info =
        filter_info(kKeepoutFilterType, keepout_mask_name_, 0.0F, 1.0F, map_frame_, mask.stamp_ns);
    auto i = write(keepout_info_, info, Topic::ros_keepout_info, ns_);
    keepout_info_sent_ = i.ok();
    s = first_error(std::move(s), std::move(i));
  }
  return s;
}

core::Status Ros2SiteFace::publish_lane_mask(const Grid16Sample& mask) {
  const auto m = to_lane_filter_mask(mask.grid, map_frame_, mask.stamp_ns);
  std::lock_guard lock(mutex_);
  auto s = write(lane_mask_, m, Topic::ros_lane_mask, ns_);
  if (!lane_info_sent_) {
    const auto info = filter_info(kLaneFilterType, lane_mask_name_, 0.0F, kLaneFilterMultiplierDeg,
                                  map_frame_, mask.stamp_ns);
    auto i = write(lane_info_, info, Topic::ros_lane_info, ns_);
    lane_info_sent_ = i.ok();
    s = first_error(std::move(s), std::move(i));
  }
  return s;
}

core::Status Ros2SiteFace::publish_regions(const RegionsSample& regions) {
  std::lock_guard lock(mutex_);
  region_defs_ = regions.regions;
  drawn_states_.reset();
  return publish_markers();
}

core::Status Ros2SiteFace::publish_region_state(const std::vector<traffic::RegionStatus>& states) {
  std::lock_guard lock(mutex_);
  states_ = states;
  if (!region_defs_ || (drawn_states_ && *drawn_states_ == states_)) {
    return {};
  }
  return publish_markers();
}

core::Status Ros2SiteFace::publish_markers() {
  const auto m = region_markers(*region_defs_, states_, map_frame_);
  auto s = write(regions_, m, Topic::ros_regions, ns_);
  if (s) {
    drawn_states_ = states_;
  }
  return s;
}

}  // namespace amr::comm
