#pragma once

#include <memory>

#include "amr/config/costmap_config.hpp"
#include "amr/costmap/fleet_layer.hpp"
#include "amr/costmap/inflation_layer.hpp"
#include "amr/costmap/lane_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/costmap/prohibition_layer.hpp"
#include "amr/costmap/region_layer.hpp"
#include "amr/costmap/static_layer.hpp"

namespace amr::costmap {

/// Typed handles to the layers a costmap was built with; nullptr for a disabled layer.
struct LayerHandles {
  StaticLayer* static_layer = nullptr;
  ObstacleLayer* obstacle = nullptr;
  InflationLayer* inflation = nullptr;
  ProhibitionLayer* prohibition = nullptr;
  LaneLayer* lane = nullptr;
  FleetLayer* fleet = nullptr;
  RegionLayer* region = nullptr;
};

struct BuiltCostmap {
  std::unique_ptr<LayeredCostmap> costmap;
  LayerHandles layers;
};

/// The lane rule of the config's `lane` section.
core::LaneRule lane_rule_of(const config::CostmapConfig& config) noexcept;

/// Start-up: a costmap with config.layers enabled in that order. Global: `geometry` is the
/// map's; rolling: the window is config.local_width_m x local_height_m at local_resolution_m,
/// snapped to the lattice of `geometry.origin`. `reference_map` (the static map's geometry)
/// is what masks must match.
BuiltCostmap build_costmap(const config::CostmapConfig& config, const core::GridGeometry& geometry,
                           bool rolling, const std::string& robot_id);

}  // namespace amr::costmap
