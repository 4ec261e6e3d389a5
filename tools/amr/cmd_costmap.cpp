#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iostream>

#include "amr/config/config_error.hpp"
#include "amr/config/costmap_config.hpp"
#include "amr/config/regions_config.hpp"
#include "amr/core/angles.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "amr/costmap/costmap_picture.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/costmap/mask_render.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace {

using namespace amr;

constexpr const char* kUsage =
    "usage: amr costmap render --map M.yaml [--prohibition P.yaml] [--lane L.yaml]\n"
    "         [--regions R.yaml] [--robots R.yaml] [--held REGION,...] --pose x,y,yaw\n"
    "         --layer master|static|obstacle|inflation|prohibition|lane|fleet|region\n"
    "         --out FILE.pgm [--color FILE.png]\n"
    "  Writes the layer's raw costs (0..255, one byte a cell, same size and orientation as\n"
    "  the map image) as PGM; --color writes a picture for people (lanes as hue, regions\n"
    "  outlined: green = held by this robot, red = not). --robots: a list of\n"
    "  {id, pose: [x, y, yaw], radius}; this robot is 'self'.\n";

core::Pose2 parse_pose(const std::string& text) {
  double v[3] = {0, 0, 0};
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = text.find(',', pos);
    const std::string part = text.substr(pos, comma == std::string::npos ? comma : comma - pos);
    try {
      v[i] = std::stod(part);
    } catch (const std::exception&) {
      throw tools::UsageError("--pose: expected x,y,yaw, got \"" + text + "\"");
    }
    if (comma == std::string::npos && i < 2) {
      throw tools::UsageError("--pose: expected x,y,yaw, got \"" + text + "\"");
    }
    pos = comma + 1;
  }
  return {v[0], v[1], v[2]};
}

int fail(const std::string& message) {
  std::cerr << "amr costmap: " << message << "\n";
  return 1;
}

int run_render(const tools::Args& args) {
  const auto map = costmap::load_map(args.required("map"));
  if (!map) {
    return fail(map.error().message);
  }
  const core::Pose2 pose = parse_pose(args.required("pose"));
  const std::string layer = args.required("layer");
  const std::string out = args.required("out");
  config::CostmapConfig cfg;
  auto built = costmap::build_costmap(cfg, map->costs.geometry(), false, "self");
  costmap::LayeredCostmap& m = *built.costmap;
  const costmap::LayerHandles& h = built.layers;
  const core::Nanoseconds t{1};
  if (auto s = h.static_layer->set_map(map->costs, t); !s) {
    return fail(s.error().message);
  }
  core::Grid<std::uint16_t> lanes;
  if (const auto p = args.get("prohibition")) {
    const auto mask = costmap::load_map(*p);
    if (!mask) {
      return fail(mask.error().message);
    }
    if (auto s = h.prohibition->set_mask(mask->costs, t); !s) {
      return fail(*p + ": " + s.error().message);
    }
  }
  if (const auto p = args.get("lane")) {
    auto loaded = costmap::load_lane_mask(*p);
    if (!loaded) {
      return fail(loaded.error().message);
    }
    lanes = *loaded;
    if (auto s = h.lane->set_lanes(std::move(*loaded), t); !s) {
      return fail(*p + ": " + s.error().message);
    }
  }
  std::vector<core::Region> regions;
  if (const auto p = args.get("regions")) {
    if (auto s = h.region->load_regions(*p, core::default_region_margin_m(cfg.robot_radius_m), t);
        !s) {
      return fail(s.error().message);
    }
    regions = config::load_regions_file(*p, core::default_region_margin_m(cfg.robot_radius_m));
  }
  costmap::GrantState grants;
  grants.held_by_me = args.list_or("held", {});
  (void)h.region->set_grants(grants);
  if (const auto p = args.get("robots")) {
    YAML::Node list;
    try {
      list = YAML::LoadFile(*p);
      for (std::size_t i = 0; i < list.size(); ++i) {
        const YAML::Node r = list[i];
        const auto xyz = r["pose"].as<std::vector<double>>();
        if (xyz.size() != 3) {
          return fail(*p + ": [" + std::to_string(i) + "].pose: expected [x, y, yaw]");
        }
        const costmap::RobotPose rp{costmap::RobotId::from(r["id"].as<std::string>()),
                                    {xyz[0], xyz[1], xyz[2]},
                                    r["radius"] ? r["radius"].as<double>() : cfg.robot_radius_m,
                                    t};
        if (auto s = h.fleet->set_robot_pose(rp); !s) {
          return fail(*p + ": [" + std::to_string(i) + "]: " + s.error().message);
        }
      }
    } catch (const YAML::Exception& e) {
      return fail(*p + ": expected a list of {id, pose: [x, y, yaw], radius}: " + e.what());
    }
  }
  if (auto s = m.set_robot_pose(pose, cfg.robot_radius_m, t); !s) {
    return fail(s.error().message);
  }
  m.update(t);
  const costmap::SnapshotHandle snap = m.acquire();
  core::Grid<std::uint8_t> costs = snap->costs();
  if (layer != "master") {
    const costmap::Layer* found = nullptr;
    for (const costmap::Layer* l : m.layers()) {
      if (l->name() == layer) {
        found = l;
      }
    }
    if (found == nullptr) {
      throw tools::UsageError(
          "--layer: expected master or one of static, obstacle, inflation, "
          "prohibition, lane, fleet, region; got \"" +
          layer + "\"");
    }
    for (int y = 0; y < costs.height(); ++y) {
      for (int x = 0; x < costs.width(); ++x) {
        costs.at({x, y}) = found->costs().at(x, y);
      }
    }
  }
  if (auto s = costmap::write_grey_image(out, costs); !s) {
    return fail(s.error().message);
  }
  if (const auto color = args.get("color")) {
    const std::vector<std::uint8_t> rgb =
        costmap::costmap_picture(costs, lanes, regions, grants, pose, cfg.robot_radius_m);
    const int w = costs.width();
    const int hh = costs.height();
    if (auto s = costmap::write_rgb_image(*color, w, hh, rgb); !s) {
      return fail(s.error().message);
    }
  }
  return 0;
}

int run_costmap(std::span<const std::string> argv) {
  if (argv.empty() || argv[0] != "render") {
    throw tools::UsageError("expected the subcommand 'render'");
  }
  const tools::Args args(
      argv.subspan(1),
      {"map", "prohibition", "lane", "regions", "robots", "held", "pose", "layer", "out", "color"},
      {});
  try {
    return run_render(args);
  } catch (const config::ConfigError& e) {
    return fail(e.what());
  }
}

}  // namespace

AMR_REGISTER_COMMAND(costmap, "render costmap layers to images", kUsage, run_costmap);
