#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iostream>

#include "amr/config/config_error.hpp"
#include "amr/config/costmap_config.hpp"
#include "amr/config/regions_config.hpp"
#include "amr/core/angles.hpp"
#include "amr/costmap/costmap_builder.hpp"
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

std::array<std::uint8_t, 3> hue(double deg) {
  const double h = std::fmod(deg, 360.0) / 60.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = 1;
      g = x;
      break;
    case 1:
      r = x;
      g = 1;
      break;
    case 2:
      g = 1;
      b = x;
      break;
    case 3:
      g = x;
      b = 1;
      break;
    case 4:
      r = x;
      b = 1;
      break;
    default:
      r = 1;
      b = x;
      break;
  }
  return {static_cast<std::uint8_t>(255 * r), static_cast<std::uint8_t>(255 * g),
          static_cast<std::uint8_t>(255 * b)};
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
    const int w = costs.width();
    const int hh = costs.height();
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(hh) * 3);
    const core::GridGeometry& g = costs.geometry();
    for (int y = 0; y < hh; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::uint8_t c = costs.at({x, y});
        std::array<std::uint8_t, 3> px{};
        if (c == core::kUnknownCost) {
          px = {90, 90, 120};
        } else {
          const auto grey = static_cast<std::uint8_t>(255 - c);
          px = {grey, grey, grey};
        }
        if (lanes.size() == costs.size() && lanes.at({x, y}) <= core::kMaxLanePixel &&
            c < core::kInscribedCost) {
          const auto tint = hue(lanes.at({x, y}) * 0.01);
          for (int k = 0; k < 3; ++k) {
            px[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(
                (px[static_cast<std::size_t>(k)] + tint[static_cast<std::size_t>(k)]) / 2);
          }
        }
        const core::Vec2 centre = g.cell_center({x, y});
        for (const core::Region& r : regions) {
          const double d = r.hull.signed_distance(centre);
          if (std::abs(d) <= g.resolution_m * 0.75) {
            const bool mine = std::find(grants.held_by_me.begin(), grants.held_by_me.end(), r.id) !=
                              grants.held_by_me.end();
            px = mine ? std::array<std::uint8_t, 3>{0, 200, 0}
                      : std::array<std::uint8_t, 3>{220, 0, 0};
          }
        }
        const std::size_t i = (static_cast<std::size_t>(hh - 1 - y) * static_cast<std::size_t>(w) +
                               static_cast<std::size_t>(x)) *
                              3;
        rgb[i] = px[0];
        rgb[i + 1] = px[1];
        rgb[i + 2] = px[2];
      }
    }
    // The robot: a blue dot with a heading tick.
    for (double s = 0.0; s <= cfg.robot_radius_m * 1.5; s += g.resolution_m * 0.5) {
      const auto c =
          g.world_to_cell({pose.x + s * std::cos(pose.yaw), pose.y + s * std::sin(pose.yaw)});
      if (c) {
        const std::size_t i =
            (static_cast<std::size_t>(hh - 1 - c->y) * static_cast<std::size_t>(w) +
             static_cast<std::size_t>(c->x)) *
            3;
        rgb[i] = 0;
        rgb[i + 1] = 60;
        rgb[i + 2] = 255;
      }
    }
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
