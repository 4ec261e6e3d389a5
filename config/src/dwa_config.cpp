#include "amr/config/dwa_config.hpp"

#include <sstream>

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

void read_section(MapReader& r, DwaConfig& c) {
  const Check positive = greater_than(0.0);
  const Check non_negative = at_least(0.0);
  r.field("max_vel_x", c.max_vel_x, non_negative)
      .field("min_vel_x", c.min_vel_x)
      .field("max_vel_theta", c.max_vel_theta, non_negative)
      .field("min_speed_theta", c.min_speed_theta, non_negative)
      .field("acc_lim_x", c.acc_lim_x, positive)
      .field("decel_lim_x", c.decel_lim_x, positive)
      .field("acc_lim_theta", c.acc_lim_theta, positive)
      .field("decel_lim_theta", c.decel_lim_theta, positive)
      .field("vx_samples", c.vx_samples, in_range(1, 1000))
      .field("vth_samples", c.vth_samples, in_range(1, 1000))
      .field("sim_time", c.sim_time, positive)
      .field("sim_granularity", c.sim_granularity, positive)
      .field("angular_sim_granularity", c.angular_sim_granularity, positive)
      .field("controller_frequency", c.controller_frequency, in_range(0.1, 1000.0))
      .field("xy_goal_tolerance", c.xy_goal_tolerance, positive)
      .field("yaw_goal_tolerance", c.yaw_goal_tolerance, positive)
      .field("trans_stopped_velocity", c.trans_stopped_velocity, non_negative)
      .field("forward_point_distance", c.forward_point_distance, non_negative)
      .field("oscillation_reset_dist", c.oscillation_reset_dist, non_negative)
      .field("forward_prune_distance", c.forward_prune_distance, positive)
      .field("oscillation_reset_angle", c.oscillation_reset_angle, non_negative);
  if (c.min_vel_x > c.max_vel_x) {
    r.report("min_vel_x", "expected a number <= max_vel_x (" + std::to_string(c.max_vel_x) +
                              "), got " + std::to_string(c.min_vel_x));
  }
  if (c.min_speed_theta > c.max_vel_theta) {
    r.report("min_speed_theta", "expected a number <= max_vel_theta (" +
                                    std::to_string(c.max_vel_theta) + "), got " +
                                    std::to_string(c.min_speed_theta));
  }
  auto critics = r.section("critics");
  critics.field("obstacle_scale", c.critics.obstacle_scale, non_negative)
      .field("path_distance_bias", c.critics.path_distance_bias, non_negative)
      .field("path_align_scale", c.critics.path_align_scale, non_negative)
      .field("goal_distance_bias", c.critics.goal_distance_bias, non_negative)
      .field("goal_align_scale", c.critics.goal_align_scale, non_negative)
      .field("oscillation_scale", c.critics.oscillation_scale, non_negative)
      .field("prefer_forward_scale", c.critics.prefer_forward_scale, non_negative)
      .field("rotate_to_goal_scale", c.critics.rotate_to_goal_scale, non_negative);
  critics.finish();
  r.finish();
}

DwaConfig load_dwa_file(const std::filesystem::path& path) {
  const YAML::Node root = load_yaml_file(path);
  IssueSink sink(path.string());
  DwaConfig config;
  if (root.IsMap() && root.size() == 1 && root["dwa"].IsDefined()) {
    MapReader top(root, "", sink);
    auto section = top.section("dwa");
    read_section(section, config);
    top.finish();
  } else {
    MapReader reader(root, "", sink);
    read_section(reader, config);
  }
  sink.throw_if_any();
  return config;
}

core::Result<DwaConfig> try_load_dwa_file(const std::filesystem::path& path) {
  try {
    return load_dwa_file(path);
  } catch (const ConfigError& e) {
    return core::make_error(core::ErrorCode::parse_error, e.what());
  }
}

namespace {

YAML::Node to_yaml(const DwaConfig& c) {
  YAML::Node n;
  n["max_vel_x"] = c.max_vel_x;
  n["min_vel_x"] = c.min_vel_x;
  n["max_vel_theta"] = c.max_vel_theta;
  n["min_speed_theta"] = c.min_speed_theta;
  n["acc_lim_x"] = c.acc_lim_x;
  n["decel_lim_x"] = c.decel_lim_x;
  n["acc_lim_theta"] = c.acc_lim_theta;
  n["decel_lim_theta"] = c.decel_lim_theta;
  n["vx_samples"] = c.vx_samples;
  n["vth_samples"] = c.vth_samples;
  n["sim_time"] = c.sim_time;
  n["sim_granularity"] = c.sim_granularity;
  n["angular_sim_granularity"] = c.angular_sim_granularity;
  n["controller_frequency"] = c.controller_frequency;
  n["xy_goal_tolerance"] = c.xy_goal_tolerance;
  n["yaw_goal_tolerance"] = c.yaw_goal_tolerance;
  n["trans_stopped_velocity"] = c.trans_stopped_velocity;
  n["forward_point_distance"] = c.forward_point_distance;
  n["oscillation_reset_dist"] = c.oscillation_reset_dist;
  n["oscillation_reset_angle"] = c.oscillation_reset_angle;
  n["forward_prune_distance"] = c.forward_prune_distance;
  YAML::Node k;
  k["obstacle_scale"] = c.critics.obstacle_scale;
  k["path_distance_bias"] = c.critics.path_distance_bias;
  k["path_align_scale"] = c.critics.path_align_scale;
  k["goal_distance_bias"] = c.critics.goal_distance_bias;
  k["goal_align_scale"] = c.critics.goal_align_scale;
  k["oscillation_scale"] = c.critics.oscillation_scale;
  k["prefer_forward_scale"] = c.critics.prefer_forward_scale;
  k["rotate_to_goal_scale"] = c.critics.rotate_to_goal_scale;
  n["critics"] = k;
  return n;
}

std::string keys_of(const YAML::Node& node, const std::string& prefix) {
  std::string out;
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (kv.second.IsMap()) {
      const std::string nested = keys_of(kv.second, prefix + key + ".");
      out += (out.empty() || nested.empty() ? "" : ", ") + nested;
    } else {
      out += (out.empty() ? "" : ", ") + prefix + key;
    }
  }
  return out;
}

}  // namespace

std::string to_yaml_text(const DwaConfig& config) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << to_yaml(config);
  return std::string(out.c_str()) + "\n";
}

core::Result<DwaConfig> with_overrides(const DwaConfig& base,
                                       const std::vector<DwaOverride>& overrides,
                                       const std::string& origin) {
  YAML::Node root = to_yaml(base);
  for (const DwaOverride& o : overrides) {
    std::string key = o.key;
    // reset(), not operator=: assigning a yaml-cpp node overwrites what it refers to.
    YAML::Node section;
    section.reset(root);
    const YAML::Node& croot = root;
    if (key.rfind("critics.", 0) == 0) {
      key = key.substr(8);
      section.reset(root["critics"]);
    } else if (!croot[key].IsDefined() && croot["critics"][key].IsDefined()) {
      section.reset(root["critics"]);
    }
    const YAML::Node& csection = section;
    if (!csection[key].IsDefined() || csection[key].IsMap()) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              origin + ": unknown DWA parameter \"" + o.key +
                                  "\" (expected one of " + keys_of(root, "") + ")");
    }
    try {
      section[key] = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      return core::make_error(
          core::ErrorCode::parse_error,
          origin + ": " + o.key + ": expected a value, got \"" + o.value + "\" (" + e.msg + ")");
    }
  }
  IssueSink sink(origin);
  DwaConfig config;
  MapReader reader(root, "", sink);
  read_section(reader, config);
  if (!sink.empty()) {
    // The values came from the caller, not a file: no line numbers.
    std::string message;
    for (ConfigIssue issue : sink.issues()) {
      issue.line = 0;
      message += (message.empty() ? "" : "; ") + issue.to_string();
    }
    return core::make_error(core::ErrorCode::invalid_argument, message);
  }
  return config;
}

}  // namespace amr::config
