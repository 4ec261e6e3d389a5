#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace amr::config {

/// One problem in a configuration file.
struct ConfigIssue {
  std::string file;      ///< path as the user gave it
  std::string key_path;  ///< dotted path, e.g. "dwa.max_vel_x"; empty for whole-file problems
  std::string message;   ///< "expected a number >= 0, got \"fast\""
  int line = 0;          ///< 1-based line in the file; 0 when unknown

  /// "config/robot.yaml: dwa.max_vel_x: expected a number >= 0, got "fast" (line 12)"
  std::string to_string() const;
};

/// Thrown by the loaders (configuration and start-up only). Carries every problem found in
/// the file, not only the first, so one edit fixes them all.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<ConfigIssue> issues);
  const std::vector<ConfigIssue>& issues() const noexcept { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

}  // namespace amr::config
