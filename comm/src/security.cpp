#include "amr/comm/security.hpp"

#include <algorithm>
#include <array>
#include <ctime>
#include <system_error>
#include <vector>

#include "amr/config/comm_config.hpp"

namespace amr::comm {
namespace {

// Tickets, replies, masks and region state decide who may enter a corridor: encrypted. Poses
// and the map are not secret on a site, but must not be forged: signed.
// The ROS 2 face (comm.ros2): what a robot or the server publishes there is what its own
// topics already say (map, costmaps and poses signed; masks and regions encrypted, as ours).
// amrd's operator side (goal, status, plan, scan) is the robot's own: a goal is a command
// (encrypted), written under the robot's identity by what runs on the robot, like its lidar.
constexpr std::array<TopicSecurity, 30> kTable{{
    {Topic::map, Protection::sign, TopicWriter::server},
    {Topic::prohibition_mask, Protection::encrypt, TopicWriter::server},
    {Topic::lane_mask, Protection::encrypt, TopicWriter::server},
    {Topic::regions, Protection::encrypt, TopicWriter::server},
    {Topic::pose, Protection::sign, TopicWriter::robot_self},
    {Topic::multi_robot, Protection::sign, TopicWriter::server},
    {Topic::fleet, Protection::sign, TopicWriter::server_to_robot},
    {Topic::ticket, Protection::encrypt, TopicWriter::any_robot},
    {Topic::ticket_reply, Protection::encrypt, TopicWriter::server},
    {Topic::own_ticket_reply, Protection::encrypt, TopicWriter::server_to_robot},
    {Topic::region_state, Protection::encrypt, TopicWriter::server},
    {Topic::status, Protection::sign, TopicWriter::robot_self},
    {Topic::plan, Protection::sign, TopicWriter::robot_self},
    {Topic::goal, Protection::encrypt, TopicWriter::robot_input},
    {Topic::scan, Protection::sign, TopicWriter::robot_input},
    {Topic::ros_map, Protection::sign, TopicWriter::server},
    {Topic::ros_keepout_mask, Protection::encrypt, TopicWriter::server},
    {Topic::ros_keepout_info, Protection::encrypt, TopicWriter::server},
    {Topic::ros_lane_mask, Protection::encrypt, TopicWriter::server},
    {Topic::ros_lane_info, Protection::encrypt, TopicWriter::server},
    {Topic::ros_regions, Protection::encrypt, TopicWriter::server},
    {Topic::ros_local_costmap, Protection::sign, TopicWriter::robot_self},
    {Topic::ros_global_costmap, Protection::sign, TopicWriter::robot_self},
    {Topic::ros_amcl_pose, Protection::sign, TopicWriter::robot_self},
    {Topic::ros_odom, Protection::sign, TopicWriter::robot_self},
    {Topic::ros_tf, Protection::sign, TopicWriter::any_robot},
    {Topic::ros_tf_static, Protection::sign, TopicWriter::robot_input},
    {Topic::ros_scan, Protection::sign, TopicWriter::robot_input},
    {Topic::ros_goal_pose, Protection::encrypt, TopicWriter::robot_input},
    {Topic::ros_initialpose, Protection::encrypt, TopicWriter::robot_input},
}};

constexpr int kMaxDomain = config::kMaxDomainId;
constexpr const char* kProbePrefix = "rt/amr_latency_probe/";

/// The governance expression of a topic: per-robot topics as a pattern ("rt/*/pose").
std::string expression(Topic t, bool ros2_face = false) {
  return dds_name(t, per_robot(t) ? "*" : "", ros2_face);
}

/// The names a topic has: its own, and where the ROS 2 face moves it (/amr/map).
std::vector<std::string> expressions(Topic t) {
  std::vector<std::string> out{expression(t)};
  if (moved_by_ros2_face(t)) {
    out.push_back(expression(t, true));
  }
  return out;
}

std::vector<std::string> names(Topic t, std::string_view robot_id) {
  std::vector<std::string> out{dds_name(t, robot_id)};
  if (moved_by_ros2_face(t)) {
    out.push_back(dds_name(t, robot_id, true));
  }
  return out;
}

/// Appends the names not yet listed: the ROS 2 face's /map is our own /map's name.
void append(std::vector<std::string>& to, const std::vector<std::string>& more) {
  for (const auto& name : more) {
    if (std::find(to.begin(), to.end(), name) == to.end()) {
      to.push_back(name);
    }
  }
}

std::string short_name(Topic t) {
  std::string n = ros_name(t, "robot");  // "/map", "/robot/pose"
  const auto slash = n.rfind('/');
  return n.substr(slash + 1);
}

const char* kind(Protection p) {
  return p == Protection::encrypt ? "ENCRYPT" : "SIGN";
}

/// Signed topics: the DATA submessage is signed (metadata SIGN covers the payload it carries),
/// the payload itself is not separately protected. Fast DDS 2.9.1 fails to decode payloads
/// protected with data_protection_kind SIGN when a writer has more than one reader (seen with
/// /multi_robot: "Error decoding encoded payload"), and the submessage signature already makes
/// them tamper-evident and origin-authenticated.
void topic_rule(std::string& out, const std::string& expr, const char* protection) {
  const bool encrypt = std::string_view(protection) == "ENCRYPT";
  out += "        <topic_rule>\n          <topic_expression>" + expr +
         "</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>" +
         protection + "</metadata_protection_kind>\n          <data_protection_kind>" +
         (encrypt ? "ENCRYPT" : "NONE") + "</data_protection_kind>\n        </topic_rule>\n";
}

std::string iso_utc(std::int64_t s) {
  const std::time_t t = static_cast<std::time_t>(s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::array<char, 32> buf{};
  const auto n = std::strftime(buf.data(), buf.size(), "%Y-%m-%dT%H:%M:%S", &tm);
  return std::string(buf.data(), n);
}

std::string xml_escape(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void topics(std::string& out, const char* verb, const std::vector<std::string>& names) {
  out += "        <" + std::string(verb) + ">\n          <topics>\n";
  for (const auto& n : names) {
    out += "            <topic>" + xml_escape(n) + "</topic>\n";
  }
  out += "          </topics>\n        </" + std::string(verb) + ">\n";
}

std::string permissions(std::string_view grant, std::string_view subject, GrantValidity v,
                        const std::vector<std::string>& publish,
                        const std::vector<std::string>& subscribe) {
  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- Generated by `amr keystore` from the comm topic table; do not edit by hand. -->\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n"
      "    <grant name=\"" +
      xml_escape(grant) + "\">\n      <subject_name>" + xml_escape(subject) +
      "</subject_name>\n      <validity>\n        <not_before>" + iso_utc(v.not_before_s) +
      "</not_before>\n        <not_after>" + iso_utc(v.not_after_s) +
      "</not_after>\n      </validity>\n      <allow_rule>\n"
      "        <domains>\n          <id_range>\n            <min>0</min>\n            <max>" +
      std::to_string(kMaxDomain) + "</max>\n          </id_range>\n        </domains>\n";
  topics(out, "publish", publish);
  topics(out, "subscribe", subscribe);
  out +=
      "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  "
      "</permissions>\n</dds>\n";
  return out;
}

}  // namespace

std::span<const TopicSecurity> secure_topic_table() noexcept {
  return kTable;
}

std::string latency_probe_topic(Topic like) {
  return kProbePrefix + short_name(like);
}

std::string governance_xml() {
  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- Generated by `amr keystore` from the comm topic table; do not edit by hand. -->\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_domain_governance.xsd\">\n"
      "  <domain_access_rules>\n    <domain_rule>\n"
      "      <domains>\n        <id_range>\n          <min>0</min>\n          <max>" +
      std::to_string(kMaxDomain) +
      "</max>\n        </id_range>\n      </domains>\n"
      "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
      "      <enable_join_access_control>true</enable_join_access_control>\n"
      "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
      "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
      "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
      "      <topic_access_rules>\n";
  std::vector<std::string> ruled;  // one rule per name (first row wins: /map is signed)
  for (const auto& row : kTable) {
    for (const auto& expr : expressions(row.topic)) {
      if (std::find(ruled.begin(), ruled.end(), expr) == ruled.end()) {
        ruled.push_back(expr);
        topic_rule(out, expr, kind(row.protection));
      }
    }
  }
  std::vector<std::string> probes;  // /<robot>/ticket_reply and /ticket_reply share one
  for (const auto& row : kTable) {
    if (ros2_face_topic(row.topic)) {
      continue;  // the probes measure the product's own topics
    }
    const std::string probe = latency_probe_topic(row.topic);
    if (std::find(probes.begin(), probes.end(), probe) == probes.end()) {
      probes.push_back(probe);
      topic_rule(out, probe, kind(row.protection));
    }
  }
  // Anything not in the table: access-controlled (and so denied by every permissions document).
  topic_rule(out, "*", "ENCRYPT");
  out += "      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return out;
}

std::string robot_permissions_xml(std::string_view subject, std::string_view robot_id,
                                  GrantValidity validity) {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  for (const auto& row : kTable) {
    const std::string_view own = per_robot(row.topic) ? robot_id : std::string_view{};
    switch (row.writer) {
      case TopicWriter::robot_self:
      case TopicWriter::any_robot:
        append(publish, names(row.topic, own));
        break;
      case TopicWriter::server:
      case TopicWriter::server_to_robot:
        append(subscribe, names(row.topic, own));
        break;
      case TopicWriter::robot_input:
        append(publish, names(row.topic, own));
        append(subscribe, names(row.topic, own));
        break;
    }
  }
  return permissions(robot_id, subject, validity, publish, subscribe);
}

std::string server_permissions_xml(std::string_view subject, GrantValidity validity) {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  for (const auto& row : kTable) {
    const bool writes =
        row.writer == TopicWriter::server || row.writer == TopicWriter::server_to_robot;
    // Of what robots write the server reads poses and tickets only (status, plan and the ROS 2
    // face are for operators and ROS 2 tools); a robot's inputs are its own.
    if (!writes && row.topic != Topic::pose && row.topic != Topic::ticket) {
      continue;
    }
    append(writes ? publish : subscribe, expressions(row.topic));
  }
  publish.emplace_back(kProbePrefix + std::string("*"));
  subscribe.emplace_back(kProbePrefix + std::string("*"));
  return permissions(kServerIdentity, subject, validity, publish, subscribe);
}

KeystorePaths keystore_paths(const std::filesystem::path& keystore, std::string_view identity) {
  const auto id = keystore / "identities" / std::string(identity);
  return {keystore / "ca" / "identity_ca.pem",
          keystore / "ca" / "permissions_ca.pem",
          keystore / "governance.p7s",
          id / "cert.pem",
          id / "key.pem",
          id / "permissions.p7s"};
}

core::Result<KeystorePaths> find_keystore(const std::filesystem::path& keystore,
                                          std::string_view identity) {
  auto p = keystore_paths(keystore, identity);
  const std::string add =
      identity == kServerIdentity
          ? "amr keystore add-server " + keystore.string()
          : "amr keystore add " + keystore.string() + " " + std::string(identity);
  const std::pair<const std::filesystem::path*, std::string> files[] = {
      {&p.identity_ca, "amr keystore init " + keystore.string()},
      {&p.permissions_ca, "amr keystore init " + keystore.string()},
      {&p.governance, "amr keystore init " + keystore.string()},
      {&p.certificate, add},
      {&p.private_key, add},
      {&p.permissions, add}};
  for (const auto& [file, fix] : files) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*file, ec)) {
      return core::make_error(core::ErrorCode::not_found,
                              "comm.keystore: " + file->string() + " missing for identity \"" +
                                  std::string(identity) + "\" (create it with `" + fix + "`)");
    }
  }
  return p;
}

}  // namespace amr::comm
