#include "amr/comm/qos.hpp"

namespace amr::comm {
namespace dds = eprosima::fastdds::dds;

TopicQosSpec topic_qos(Topic topic) {
  TopicQosSpec s;
  switch (topic) {
    case Topic::map:
    case Topic::prohibition_mask:
    case Topic::lane_mask:
      s.transient_local = true;
      s.large = true;
      break;
    case Topic::regions:
    case Topic::region_state:
      s.transient_local = true;
      break;
    case Topic::pose:
      // Rate data: the newest sample is all that matters, a lost one is replaced by the next.
      s.reliable = false;
      s.liveliness_lease = kPoseLivelinessLease;
      break;
    case Topic::multi_robot:
      s.reliable = false;
      break;
    case Topic::fleet:
      // Near lists and deltas (relay_radius_m): a delta names only the robots that moved, so
      // a reader that keeps only the newest sample would drop the others' updates.
      s.reliable = false;
      s.depth = 16;
      s.writer_depth = 1;  // one writer per robot on the server
      break;
    case Topic::ticket:
    case Topic::ticket_reply:
      // Every ticket and reply counts; a burst (reconnect of a fleet) must not drop any.
      s.depth = 64;
      break;
    case Topic::own_ticket_reply:
      // One robot's replies: a few in flight at most (a reserve, its grant, a release). One
      // writer per robot on the server, each slot pre-sized to the reply's bound (~26 kB).
      s.depth = 8;
      break;
    case Topic::goal:
      // A goal is a command: reliable; a few in flight if an operator sends them quickly.
      s.depth = 8;
      break;
    case Topic::status:
    case Topic::plan:
      // The newest status (plan) reaches a late `amr ctl robots` (dashboard, rviz2) at once.
      s.transient_local = true;
      break;
    case Topic::scan:
      // Sensor data at 10 Hz: the next sweep replaces a lost one.
      s.reliable = false;
      break;
    // The ROS 2 face: the QoS the ROS 2 tools and Nav2 use for these topics.
    case Topic::ros_map:
    case Topic::ros_keepout_mask:
    case Topic::ros_lane_mask:
    case Topic::ros_local_costmap:
    case Topic::ros_global_costmap:
      // map_server and Nav2's costmap publisher: reliable, transient local, depth 1.
      s.transient_local = true;
      s.large = true;
      break;
    case Topic::ros_keepout_info:
    case Topic::ros_lane_info:
    case Topic::ros_regions:
    case Topic::ros_amcl_pose:
      // Nav2's filter info and amcl_pose: the newest reaches a late rviz2 at once.
      s.transient_local = true;
      break;
    case Topic::ros_odom:
      s.depth = 10;  // rclcpp's default QoS (reliable, volatile, keep last 10)
      break;
    case Topic::ros_tf:
      s.depth = 100;  // tf2_ros::DynamicBroadcasterQoS / DynamicListenerQoS
      break;
    case Topic::ros_tf_static:
      // tf2_ros::StaticBroadcasterQoS (depth 1) and StaticListenerQoS (depth 100): the reader
      // keeps every static transform of every broadcaster.
      s.transient_local = true;
      s.depth = 100;
      s.writer_depth = 1;
      break;
    case Topic::ros_scan:
      // rclcpp::SensorDataQoS: best effort, volatile, depth 5 (matches best-effort and
      // reliable lidar drivers alike).
      s.reliable = false;
      s.depth = 5;
      break;
    case Topic::ros_goal_pose:
    case Topic::ros_initialpose:
      // rviz2's tools publish reliable, volatile; a command must not be dropped.
      s.depth = 10;
      break;
  }
  return s;
}

namespace {

eprosima::fastrtps::Duration_t to_duration(core::Nanoseconds t) {
  if (t.count() == 0) {
    return eprosima::fastrtps::c_TimeInfinite;
  }
  const auto sec = static_cast<std::int32_t>(t.count() / 1'000'000'000);
  const auto nsec = static_cast<std::uint32_t>(t.count() % 1'000'000'000);
  return eprosima::fastrtps::Duration_t(sec, nsec);
}

template <class Q>
void apply_common(Q& q, const TopicQosSpec& s) {
  q.reliability().kind =
      s.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind =
      s.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = s.depth;
  q.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = to_duration(s.liveliness_lease);
  if (s.liveliness_lease.count() > 0) {
    q.liveliness().announcement_period = to_duration(s.liveliness_lease / 4);
  }
  // Unbounded sequences: size the history to each sample rather than to a nominal bound.
  q.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

}  // namespace

dds::DataWriterQos writer_qos(Topic topic) {
  const TopicQosSpec s = topic_qos(topic);
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  apply_common(q, s);
  if (s.writer_depth > 0) {
    q.history().depth = s.writer_depth;
  }
  if (s.large) {
    q.publish_mode().kind = dds::ASYNCHRONOUS_PUBLISH_MODE;
  }
  if (s.reliable) {
    // Resend lost fragments quickly: a 4 MB grid is ~70 fragments over UDP.
    q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  }
  return q;
}

dds::DataReaderQos reader_qos(Topic topic) {
  const TopicQosSpec s = topic_qos(topic);
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  apply_common(q, s);
  return q;
}

}  // namespace amr::comm
