#include "amr/costmap/mask_render.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "amr/core/angles.hpp"
#include "amr/core/lane_rule.hpp"
#include "amr/core/polygon.hpp"
#include "amr/costmap/map_io.hpp"

namespace amr::costmap {
namespace {

bool inside_even_odd(std::span<const core::Vec2> poly, core::Vec2 p) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const core::Vec2 a = poly[i];
    const core::Vec2 b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
  }
  return inside;
}

/// Cell box of world points (grown by `margin_m`), clipped to the grid.
template <class T>
void for_cells_near(const core::Grid<T>& grid, std::span<const core::Vec2> pts, double margin_m,
                    auto&& f) {
  const core::GridGeometry& g = grid.geometry();
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const core::Vec2 p : pts) {
    for (const double dx : {-margin_m, margin_m}) {
      for (const double dy : {-margin_m, margin_m}) {
        const core::Vec2 c = g.world_to_grid({p.x + dx, p.y + dy});
        x0 = std::min(x0, c.x);
        y0 = std::min(y0, c.y);
        x1 = std::max(x1, c.x);
        y1 = std::max(y1, c.y);
      }
    }
  }
  const int cx0 = std::max(0, static_cast<int>(std::floor(x0)) - 1);
  const int cy0 = std::max(0, static_cast<int>(std::floor(y0)) - 1);
  const int cx1 = std::min(g.width, static_cast<int>(std::ceil(x1)) + 1);
  const int cy1 = std::min(g.height, static_cast<int>(std::ceil(y1)) + 1);
  for (int y = cy0; y < cy1; ++y) {
    for (int x = cx0; x < cx1; ++x) {
      f(core::Cell{x, y}, g.cell_center({x, y}));
    }
  }
}

}  // namespace

template <class T>
void fill_polygon(core::Grid<T>& grid, std::span<const core::Vec2> outline, T value) {
  if (outline.size() < 3) {
    return;
  }
  for_cells_near(grid, outline, 0.0, [&](core::Cell c, core::Vec2 w) {
    if (inside_even_odd(outline, w)) {
      grid.at(c) = value;
    }
  });
}
template void fill_polygon(core::Grid<std::uint8_t>&, std::span<const core::Vec2>, std::uint8_t);
template void fill_polygon(core::Grid<std::uint16_t>&, std::span<const core::Vec2>, std::uint16_t);

std::uint16_t lane_pixel_of(double direction_rad) noexcept {
  double deg = core::rad_to_deg(direction_rad);
  deg = std::fmod(deg, 360.0);
  if (deg < 0.0) {
    deg += 360.0;
  }
  const long v = std::lround(deg * 100.0) % 36000;
  return static_cast<std::uint16_t>(v);
}

void draw_lane_polyline(core::Grid<std::uint16_t>& lanes, std::span<const core::Vec2> points,
                        double width_m) {
  if (points.size() < 2) {
    return;
  }
  const double half = width_m / 2.0;
  for_cells_near(lanes, points, half, [&](core::Cell c, core::Vec2 w) {
    double best = half;
    int best_seg = -1;
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const double d = core::distance_to_segment(w, points[i], points[i + 1]);
      if (d <= best) {
        best = d;
        best_seg = static_cast<int>(i);
      }
    }
    if (best_seg >= 0) {
      const core::Vec2 a = points[static_cast<std::size_t>(best_seg)];
      const core::Vec2 b = points[static_cast<std::size_t>(best_seg) + 1];
      lanes.at(c) = lane_pixel_of(std::atan2(b.y - a.y, b.x - a.x));
    }
  });
}

namespace {

core::Error spec_error(const std::filesystem::path& spec, const std::string& key,
                       const std::string& what) {
  return core::make_error(core::ErrorCode::parse_error, spec.string() + ": " + key + ": " + what);
}

bool read_points(const YAML::Node& node, std::vector<core::Vec2>& out) {
  if (!node.IsSequence()) {
    return false;
  }
  out.clear();
  try {
    for (const auto& p : node) {
      if (!p.IsSequence() || p.size() != 2) {
        return false;
      }
      out.push_back({p[0].as<double>(), p[1].as<double>()});
      if (!std::isfinite(out.back().x) || !std::isfinite(out.back().y)) {
        return false;
      }
    }
  } catch (const YAML::Exception&) {
    return false;
  }
  return true;
}

}  // namespace

core::Status render_mask_spec(const std::filesystem::path& spec, const MaskOutputs& outputs) {
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(spec.string());
  } catch (const YAML::Exception& e) {
    return core::make_error(core::ErrorCode::parse_error,
                            spec.string() + ": cannot read the mask spec: " + e.what());
  }
  if (!doc.IsMap() || !doc["map"].IsScalar()) {
    return spec_error(spec, "map", "expected the map_server YAML the masks are drawn over");
  }
  const std::filesystem::path map_path = spec.parent_path() / doc["map"].Scalar();
  const auto map = load_map(map_path);
  if (!map) {
    return map.error();
  }
  const core::GridGeometry g = map->costs.geometry();
  MapMetadata meta = map->metadata;
  std::vector<core::Vec2> pts;
  if (!outputs.prohibition_yaml.empty()) {
    core::Grid<std::uint8_t> mask(g, 254);  // free
    const YAML::Node zones = doc["prohibition"];
    for (std::size_t i = 0; zones.IsSequence() && i < zones.size(); ++i) {
      const std::string key = "prohibition[" + std::to_string(i) + "].polygon";
      if (!read_points(zones[i]["polygon"], pts) || pts.size() < 3) {
        return spec_error(spec, key, "expected a list of at least 3 [x, y] points");
      }
      fill_polygon<std::uint8_t>(mask, pts, 0);  // black = prohibited
    }
    meta.image = outputs.prohibition_yaml.stem().string() + ".pgm";
    meta.mode = MapMode::trinary;
    meta.negate = false;
    if (auto s = write_map(outputs.prohibition_yaml, meta, mask); !s) {
      return s;
    }
  }
  if (!outputs.lane_yaml.empty()) {
    core::Grid<std::uint16_t> lanes(g, core::kNoLane);
    const YAML::Node list = doc["lanes"];
    for (std::size_t i = 0; list.IsSequence() && i < list.size(); ++i) {
      const YAML::Node lane = list[i];
      const std::string key = "lanes[" + std::to_string(i) + "]";
      if (lane["polygon"].IsDefined()) {
        if (!read_points(lane["polygon"], pts) || pts.size() < 3) {
          return spec_error(spec, key + ".polygon", "expected at least 3 [x, y] points");
        }
        double deg = 0.0;
        try {
          deg = lane["direction_deg"].as<double>();
        } catch (const YAML::Exception&) {
          return spec_error(spec, key + ".direction_deg",
                            "expected a number (degrees, counter-clockwise from +x)");
        }
        fill_polygon<std::uint16_t>(lanes, pts, lane_pixel_of(core::deg_to_rad(deg)));
      } else if (lane["polyline"].IsDefined()) {
        double width = 0.0;
        if (!read_points(lane["polyline"], pts) || pts.size() < 2) {
          return spec_error(spec, key + ".polyline", "expected at least 2 [x, y] points");
        }
        try {
          width = lane["width"].as<double>();
        } catch (const YAML::Exception&) {
          width = -1.0;
        }
        if (!(width > 0.0)) {
          return spec_error(spec, key + ".width", "expected a number > 0 [m]");
        }
        draw_lane_polyline(lanes, pts, width);
      } else {
        return spec_error(spec, key, "expected a polygon (with direction_deg) or a polyline");
      }
    }
    meta.image = outputs.lane_yaml.stem().string() + ".png";
    if (auto s = write_lane_mask(outputs.lane_yaml, meta, lanes); !s) {
      return s;
    }
  }
  return {};
}

core::Status write_grey_image(const std::filesystem::path& file,
                              const core::Grid<std::uint8_t>& g) {
  cv::Mat image(g.height(), g.width(), CV_8UC1);
  for (int row = 0; row < g.height(); ++row) {
    for (int col = 0; col < g.width(); ++col) {
      image.at<std::uint8_t>(row, col) = g.at({col, g.height() - 1 - row});
    }
  }
  try {
    if (cv::imwrite(file.string(), image)) {
      return {};
    }
  } catch (const cv::Exception&) {
  }
  return core::make_error(core::ErrorCode::io_error,
                          file.string() + ": cannot write (expected a .pgm or .png name)");
}

core::Status write_rgb_image(const std::filesystem::path& file, int width, int height,
                             const std::vector<std::uint8_t>& rgb) {
  cv::Mat image(height, width, CV_8UC3);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const std::size_t i = (static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(col)) *
                            3;
      image.at<cv::Vec3b>(row, col) = cv::Vec3b(rgb[i + 2], rgb[i + 1], rgb[i]);  // BGR
    }
  }
  try {
    if (cv::imwrite(file.string(), image)) {
      return {};
    }
  } catch (const cv::Exception&) {
  }
  return core::make_error(core::ErrorCode::io_error, file.string() + ": cannot write picture");
}

}  // namespace amr::costmap
