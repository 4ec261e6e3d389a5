#pragma once

#include <filesystem>

#include "amr/comm/robot_ops.hpp"
#include "amr/dashboard/operator_actions.hpp"
#include "amr/dashboard/site_view.hpp"

namespace amr::dashboard {

/// The operator actions of a real site: a release goes to the traffic server's control
/// socket (`release-lost REGION HOLDER`: `amr ctl release`, refused unless still so held), a goal
/// to `/<robot>/goal` (exactly `amr ctl goto`), and the answer is read back from the robot's
/// status.
class SiteActions final : public OperatorActions {
 public:
  SiteActions(const SiteView& view, comm::OperatorPort& port, std::filesystem::path control_socket)
      : view_(view), port_(port), control_socket_(std::move(control_socket)) {}

  core::Result<std::string> release(const std::string& region,
                                    const std::string& lost_holder) override;
  core::Result<std::string> send_goal(const std::string& robot, const core::Pose2& goal) override;

 private:
  const SiteView& view_;
  comm::OperatorPort& port_;
  std::filesystem::path control_socket_;
};

}  // namespace amr::dashboard
