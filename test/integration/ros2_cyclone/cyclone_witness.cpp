#include "cyclone_witness.hpp"

#include <dds/dds.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "geometry_msgs/msg/PoseStamped.h"
#include "nav_msgs/msg/OccupancyGrid.h"
#include "nav_msgs/msg/Odometry.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace amr::test::cyclone {
namespace {

using namespace std::chrono_literals;

std::int64_t stamp_ns(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<std::int64_t>(t.sec) * 1'000'000'000 + static_cast<std::int64_t>(t.nanosec);
}

std::string text(const char* s) {
  return s == nullptr ? std::string() : std::string(s);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot read the Cyclone DDS configuration " + path);
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The QoS rmw_cyclonedds gives a subscription / publisher of that kind, with XCDR1 as it
/// requests for every ROS 2 type (Humble and Jazzy).
dds_qos_t* qos(bool reliable, bool transient_local, int depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(1));
  dds_qset_durability(q,
                      transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

/// Takes loaned samples of `reader` until one arrives or `timeout`; `use` sees each valid one.
template <class Sample, class Use>
bool take_until(dds_entity_t reader, std::chrono::milliseconds timeout, Use use) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool any = false;
  do {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const int n = dds_take(reader, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (infos[i].valid_data) {
        any = true;
        if (use(*static_cast<const Sample*>(samples[i]))) {
          dds_return_loan(reader, samples, n);
          return true;
        }
      }
    }
    if (n > 0) {
      dds_return_loan(reader, samples, n);
    }
    if (n <= 0) {
      std::this_thread::sleep_for(20ms);
    }
  } while (std::chrono::steady_clock::now() < deadline);
  return any;
}

}  // namespace

struct Witness::Impl {
  dds_entity_t domain = 0;
  dds_entity_t participant = 0;
  std::map<std::string, dds_entity_t> readers;
  std::map<std::string, dds_entity_t> writers;

  dds_entity_t reader(const std::string& name, const dds_topic_descriptor_t* desc,
                      bool transient_local, int depth) {
    if (const auto it = readers.find(name); it != readers.end()) {
      return it->second;
    }
    const dds_entity_t topic = dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr);
    if (topic < 0) {
      throw std::runtime_error("Cyclone refused topic " + name + ": " + dds_strretcode(topic));
    }
    dds_qos_t* q = qos(true, transient_local, depth);
    const dds_entity_t r = dds_create_reader(participant, topic, q, nullptr);
    dds_delete_qos(q);
    if (r < 0) {
      throw std::runtime_error("Cyclone refused a reader on " + name + ": " + dds_strretcode(r));
    }
    readers[name] = r;
    return r;
  }
};

Witness::Witness(int domain, const std::string& config_file) : impl_(new Impl) {
  const std::string config = read_file(config_file);
  impl_->domain = dds_create_domain(static_cast<dds_domainid_t>(domain), config.c_str());
  if (impl_->domain < 0) {
    const std::string why = dds_strretcode(impl_->domain);
    delete impl_;
    throw std::runtime_error("Cyclone refused domain " + std::to_string(domain) + " with " +
                             config_file + ": " + why);
  }
  impl_->participant =
      dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  if (impl_->participant < 0) {
    const std::string why = dds_strretcode(impl_->participant);
    dds_delete(impl_->domain);
    delete impl_;
    throw std::runtime_error("Cyclone refused a participant: " + why);
  }
}

Witness::~Witness() {
  dds_delete(impl_->participant);
  dds_delete(impl_->domain);
  delete impl_;
}

std::optional<GridSeen> Witness::grid(const std::string& topic, std::chrono::milliseconds timeout) {
  const dds_entity_t r = impl_->reader(topic, &nav_msgs_msg_dds__OccupancyGrid__desc, true, 1);
  std::optional<GridSeen> seen;
  take_until<nav_msgs_msg_dds__OccupancyGrid_>(r, timeout, [&](const auto& m) {
    GridSeen g;
    g.frame_id = text(m.header.frame_id);
    g.stamp_ns = stamp_ns(m.header.stamp);
    g.width = m.info.width;
    g.height = m.info.height;
    g.resolution = m.info.resolution;
    g.origin_x = m.info.origin.position.x;
    g.origin_y = m.info.origin.position.y;
    g.data.assign(reinterpret_cast<const std::int8_t*>(m.data._buffer),
                  reinterpret_cast<const std::int8_t*>(m.data._buffer) + m.data._length);
    seen = std::move(g);
    return true;
  });
  return seen;
}

std::optional<MarkersSeen> Witness::markers(const std::string& topic,
                                            std::chrono::milliseconds timeout) {
  const dds_entity_t r =
      impl_->reader(topic, &visualization_msgs_msg_dds__MarkerArray__desc, true, 1);
  std::optional<MarkersSeen> seen;
  take_until<visualization_msgs_msg_dds__MarkerArray_>(r, timeout, [&](const auto& m) {
    MarkersSeen s;
    for (std::uint32_t i = 0; i < m.markers._length; ++i) {
      const auto& k = m.markers._buffer[i];
      s.actions.push_back(k.action);
      if (k.type == 4) {  // LINE_STRIP
        ++s.line_strips;
      }
      if (const std::string t = text(k.text); !t.empty()) {
        s.texts.push_back(t);
      }
    }
    seen = std::move(s);
    return true;
  });
  return seen;
}

std::optional<OdomSeen> Witness::odom(const std::string& topic, std::chrono::milliseconds timeout) {
  const dds_entity_t r = impl_->reader(topic, &nav_msgs_msg_dds__Odometry__desc, false, 10);
  std::optional<OdomSeen> seen;
  take_until<nav_msgs_msg_dds__Odometry_>(r, timeout, [&](const auto& m) {
    OdomSeen o;
    o.frame_id = text(m.header.frame_id);
    o.child_frame_id = text(m.child_frame_id);
    o.stamp_ns = stamp_ns(m.header.stamp);
    o.x = m.pose.pose.position.x;
    o.y = m.pose.pose.position.y;
    o.qz = m.pose.pose.orientation.z;
    o.qw = m.pose.pose.orientation.w;
    o.vx = m.twist.twist.linear.x;
    seen = o;
    return true;
  });
  return seen;
}

std::vector<TransformSeen> Witness::transforms(std::chrono::milliseconds timeout,
                                               const std::vector<std::string>& wanted_children) {
  const dds_entity_t r = impl_->reader("rt/tf", &tf2_msgs_msg_dds__TFMessage__desc, false, 100);
  std::vector<TransformSeen> seen;
  const auto all_seen = [&] {
    for (const auto& c : wanted_children) {
      bool found = false;
      for (const auto& t : seen) {
        found = found || t.child == c;
      }
      if (!found) {
        return false;
      }
    }
    return true;
  };
  take_until<tf2_msgs_msg_dds__TFMessage_>(r, timeout, [&](const auto& m) {
    for (std::uint32_t i = 0; i < m.transforms._length; ++i) {
      const auto& t = m.transforms._buffer[i];
      seen.push_back({text(t.header.frame_id), text(t.child_frame_id), t.transform.translation.x,
                      t.transform.translation.y, stamp_ns(t.header.stamp)});
    }
    return all_seen();
  });
  return seen;
}

bool Witness::send_goal(const std::string& topic, const std::string& frame_id, double x, double y,
                        double yaw, std::chrono::milliseconds timeout) {
  dds_entity_t w = 0;
  if (const auto it = impl_->writers.find(topic); it != impl_->writers.end()) {
    w = it->second;
  } else {
    const dds_entity_t t =
        dds_create_topic(impl_->participant, &geometry_msgs_msg_dds__PoseStamped__desc,
                         topic.c_str(), nullptr, nullptr);
    dds_qos_t* q = qos(true, false, 1);
    w = dds_create_writer(impl_->participant, t, q, nullptr);
    dds_delete_qos(q);
    if (w < 0) {
      throw std::runtime_error("Cyclone refused a writer on " + topic + ": " + dds_strretcode(w));
    }
    impl_->writers[topic] = w;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  dds_publication_matched_status_t st{};
  while (dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK && st.current_count == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      return false;
    }
    std::this_thread::sleep_for(20ms);
  }
  geometry_msgs_msg_dds__PoseStamped_ m{};
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
  m.header.stamp.sec = static_cast<std::int32_t>(ns / 1'000'000'000);
  m.header.stamp.nanosec = static_cast<std::uint32_t>(ns % 1'000'000'000);
  std::string frame = frame_id;
  m.header.frame_id = frame.data();
  m.pose.position.x = x;
  m.pose.position.y = y;
  m.pose.orientation.z = std::sin(yaw / 2.0);
  m.pose.orientation.w = std::cos(yaw / 2.0);
  return dds_write(w, &m) == DDS_RETCODE_OK;
}

}  // namespace amr::test::cyclone
