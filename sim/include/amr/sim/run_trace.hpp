#pragma once
// `amr sim --trace FILE`: one line each time a robot's state, what it waits for, the regions
// it may enter or its newest problem changes, with the sim time and its true pose. The 5 s
// progress lines show where a run ended up; the trace shows how (who waited for whom, which
// grant came when), which is what a user needs to understand a deadlock in their layout.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "amr/core/pose.hpp"
#include "amr/robot/robot_node.hpp"

namespace amr::sim {

class RunTrace {
 public:
  /// Opens (truncates) `file`; throws std::runtime_error naming it if it cannot.
  RunTrace(const std::filesystem::path& file, std::size_t robots);
  /// Writes a line for robot `i` if anything traced changed since its last line.
  void observe(double t_s, std::size_t i, const std::string& id, const robot::RobotStatus& st,
               const core::Pose2& true_pose, const std::vector<std::string>& may_enter);

 private:
  std::ofstream out_;
  std::vector<std::string> last_;
};

}  // namespace amr::sim
