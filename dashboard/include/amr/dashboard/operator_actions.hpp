#pragma once

#include <string>

#include "amr/core/pose.hpp"
#include "amr/core/result.hpp"

namespace amr::dashboard {

/// What the dashboard's operator buttons do, given by the composition root: `amr dashboard`
/// releases through the server's control socket (as `amr ctl release`) and sends goals on
/// `/<robot>/goal` (as `amr ctl goto`). Called on an HTTP thread; may block for a few seconds.
class OperatorActions {
 public:
  virtual ~OperatorActions() = default;
  /// Operator release of `region`, only while `lost_holder` holds it and is lost (the
  /// server checks, the page's view may be a moment old); the message says what it answered.
  virtual core::Result<std::string> release(const std::string& region,
                                            const std::string& lost_holder) = 0;
  /// A navigation goal for `robot` in the map frame; the message says what became of it.
  virtual core::Result<std::string> send_goal(const std::string& robot,
                                              const core::Pose2& goal) = 0;
};

}  // namespace amr::dashboard
