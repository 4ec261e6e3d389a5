#include "amr/sim/run_trace.hpp"

#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace amr::sim {

RunTrace::RunTrace(const std::filesystem::path& file, std::size_t robots)
    : out_(file), last_(robots) {
  if (!out_) {
    throw std::runtime_error("--trace " + file.string() + ": cannot be written");
  }
}

void RunTrace::observe(double t_s, std::size_t i, const std::string& id,
                       const robot::RobotStatus& st, const core::Pose2& true_pose,
                       const std::vector<std::string>& may_enter) {
  std::ostringstream key;
  key << robot::to_string(st.state);
  if (!st.waiting_for.empty()) {
    key << " for " << st.waiting_for;
  }
  key << " step " << std::min(st.step + 1, st.steps) << "/" << st.steps << " may_enter [";
  for (std::size_t k = 0; k < may_enter.size(); ++k) {
    key << (k ? " " : "") << may_enter[k];
  }
  key << "]";
  if (st.local_planner != "ok") {
    key << " dwa: " << st.local_planner;
  }
  if (!st.last_problem.empty()) {
    key << " | " << st.last_problem;
  }
  std::string line = key.str();
  if (line == last_.at(i)) {
    return;
  }
  last_[i] = line;
  out_ << std::fixed << std::setprecision(2) << "t=" << t_s << " " << id << " (" << true_pose.x
       << ", " << true_pose.y << ", " << true_pose.yaw << ") " << line << "\n";
  out_.flush();
}

}  // namespace amr::sim
