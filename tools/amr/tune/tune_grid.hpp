#pragma once

#include <string>
#include <vector>

#include "amr/config/dwa_config.hpp"

namespace amr::tools::tune {

/// One point of the grid: the parameters it sets and the full DWA set they give.
struct ParamSet {
  std::vector<config::DwaOverride> overrides;
  config::DwaConfig dwa;
  /// "max_vel_x=0.3 path_distance_bias=16" (the grid's own spelling of each value).
  std::string label() const;
};

/// Expands `--grid "key=v1,v2;key2=w1,w2"` into the cartesian product over `base`, the first
/// key varying slowest. Every set is validated before anything runs; a malformed grid, a
/// repeated or unknown key or a value the DWA loader refuses throws UsageError naming --grid,
/// the key and what was expected.
std::vector<ParamSet> expand_grid(const std::string& grid, const config::DwaConfig& base);

}  // namespace amr::tools::tune
