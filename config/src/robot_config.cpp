#include "amr/config/robot_config.hpp"

#include <string>

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

RobotConfig load_robot_config(const std::filesystem::path& path) {
  const YAML::Node root = load_yaml_file(path);
  IssueSink sink(path.string());
  MapReader reader(root, "", sink);
  RobotConfig config;
  auto can = reader.section("can");
  read_section(can, config.can);
  auto wheels = reader.section("wheels");
  read_section(wheels, config.wheels);
  auto control = reader.section("control");
  read_section(control, config.control);
  auto amcl = reader.section("amcl");
  read_section(amcl, config.amcl);
  auto costmap = reader.section("costmap");
  read_section(costmap, config.costmap);
  if (config.costmap.rt_priority > 0 && config.costmap.rt_priority >= config.control.rt_priority) {
    costmap.report("rt_priority", "expected a priority below control.rt_priority (" +
                                      std::to_string(config.control.rt_priority) + "), got " +
                                      std::to_string(config.costmap.rt_priority));
  }
  auto dwa = reader.section("dwa");
  read_section(dwa, config.dwa);
  auto planning = reader.section("planning");
  read_section(planning, config.planning);
  auto comm = reader.section("comm");
  read_section(comm, config.comm);
  reader.finish();
  sink.throw_if_any();
  return config;
}

core::Result<RobotConfig> try_load_robot_config(const std::filesystem::path& path) {
  try {
    return load_robot_config(path);
  } catch (const ConfigError& e) {
    return core::make_error(core::ErrorCode::parse_error, e.what());
  }
}

}  // namespace amr::config
