#include "amr/costmap/map_io.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "amr/core/lane_rule.hpp"

namespace amr::costmap {
namespace {

using core::ErrorCode;
using core::make_error;

core::Error yaml_error(const std::filesystem::path& file, const std::string& key,
                       const std::string& expected, const std::string& got) {
  return make_error(ErrorCode::parse_error,
                    file.string() + ": " + key + ": expected " + expected + ", got " + got);
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined()) {
    return "nothing (missing)";
  }
  if (node.IsScalar()) {
    return "'" + node.Scalar() + "'";
  }
  if (node.IsSequence()) {
    return "a list of " + std::to_string(node.size()) + " items";
  }
  return node.IsMap() ? "a mapping" : "nothing (null)";
}

bool as_double(const YAML::Node& node, double& out) {
  if (!node.IsDefined() || !node.IsScalar()) {
    return false;
  }
  try {
    out = node.as<double>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return std::isfinite(out);
}

}  // namespace

std::string to_string(MapMode mode) {
  switch (mode) {
    case MapMode::trinary:
      return "trinary";
    case MapMode::scale:
      return "scale";
    case MapMode::raw:
      return "raw";
  }
  return "trinary";
}

core::GridGeometry geometry_of(const MapMetadata& metadata, int width, int height) noexcept {
  core::GridGeometry g;
  g.width = width;
  g.height = height;
  g.resolution_m = metadata.resolution_m;
  g.origin = metadata.origin;
  return g;
}

namespace {

/// Reads the keys; `map_keys` = the thresholds and negate are required (Nav2 map_io).
core::Result<MapMetadata> read_yaml(const std::filesystem::path& path, bool map_keys) {
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(path.string());
  } catch (const YAML::BadFile&) {
    return make_error(ErrorCode::io_error, path.string() + ": cannot open the map YAML");
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::parse_error, path.string() + ": not valid YAML: " + e.what());
  }
  if (!doc.IsMap()) {
    return yaml_error(path, "(top level)", "a mapping", describe(doc));
  }
  MapMetadata m;
  const YAML::Node image = doc["image"];
  if (!image.IsDefined() || !image.IsScalar() || image.Scalar().empty()) {
    return yaml_error(path, "image", "an image file name", describe(image));
  }
  m.image = image.Scalar();
  if (!as_double(doc["resolution"], m.resolution_m) || m.resolution_m <= 0.0) {
    return yaml_error(path, "resolution", "a number > 0 [m/pixel]", describe(doc["resolution"]));
  }
  const YAML::Node origin = doc["origin"];
  if (!origin.IsSequence() || origin.size() != 3 || !as_double(origin[0], m.origin.x) ||
      !as_double(origin[1], m.origin.y) || !as_double(origin[2], m.origin.yaw)) {
    return yaml_error(path, "origin", "a list of 3 numbers [x, y, yaw]", describe(origin));
  }
  const YAML::Node negate = doc["negate"];
  if (negate.IsDefined()) {
    int value = -1;
    try {
      value = negate.as<int>();
    } catch (const YAML::Exception&) {
      try {
        value = negate.as<bool>() ? 1 : 0;
      } catch (const YAML::Exception&) {
        value = -1;
      }
    }
    if (value != 0 && value != 1) {
      return yaml_error(path, "negate", "0 or 1", describe(negate));
    }
    m.negate = value == 1;
  } else if (map_keys) {
    return yaml_error(path, "negate", "0 or 1", describe(negate));
  }
  for (const auto& [key, out] :
       {std::pair<const char*, double*>{"occupied_thresh", &m.occupied_thresh},
        std::pair<const char*, double*>{"free_thresh", &m.free_thresh}}) {
    const YAML::Node node = doc[key];
    if (!node.IsDefined() && !map_keys) {
      continue;
    }
    if (!as_double(node, *out) || *out < 0.0 || *out > 1.0) {
      return yaml_error(path, key, "a number in [0, 1]", describe(node));
    }
  }
  if (map_keys && m.free_thresh > m.occupied_thresh) {
    return yaml_error(path, "free_thresh", "a number <= occupied_thresh",
                      std::to_string(m.free_thresh));
  }
  const YAML::Node mode = doc["mode"];
  if (mode.IsDefined()) {
    const std::string text = mode.IsScalar() ? mode.Scalar() : "";
    if (text == "trinary") {
      m.mode = MapMode::trinary;
    } else if (text == "scale") {
      m.mode = MapMode::scale;
    } else if (text == "raw") {
      m.mode = MapMode::raw;
    } else {
      return yaml_error(path, "mode", "one of trinary, scale, raw", describe(mode));
    }
  }
  return m;
}

std::filesystem::path image_path(const std::filesystem::path& yaml_path, const MapMetadata& m) {
  return m.image.is_absolute() ? m.image : yaml_path.parent_path() / m.image;
}

core::Result<cv::Mat> read_image(const std::filesystem::path& yaml_path, const MapMetadata& m) {
  const auto file = image_path(yaml_path, m);
  cv::Mat image;
  try {
    image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::parse_error, yaml_path.string() + ": image: cannot decode " +
                                                  file.string() + ": " + e.what());
  }
  if (image.empty()) {
    return make_error(ErrorCode::io_error, yaml_path.string() + ": image: cannot read '" +
                                               file.string() +
                                               "' (expected a PGM or PNG image file)");
  }
  if (image.depth() != CV_8U && image.depth() != CV_16U) {
    return make_error(ErrorCode::parse_error, yaml_path.string() + ": image: " + file.string() +
                                                  ": expected 8- or 16-bit pixels");
  }
  return image;
}

}  // namespace

core::Result<MapMetadata> read_map_yaml(const std::filesystem::path& yaml_path) {
  return read_yaml(yaml_path, true);
}

core::Result<LoadedMap> load_map(const std::filesystem::path& yaml_path) {
  auto meta = read_yaml(yaml_path, true);
  if (!meta) {
    return meta.error();
  }
  auto image_result = read_image(yaml_path, *meta);
  if (!image_result) {
    return image_result.error();
  }
  const cv::Mat& image = *image_result;
  const MapMetadata& m = *meta;
  const int width = image.cols;
  const int height = image.rows;
  const int channels = image.channels();
  const bool has_alpha = channels == 2 || channels == 4;
  const int colour_channels = channels >= 3 ? 3 : 1;
  const double max_value = image.depth() == CV_16U ? 65535.0 : 255.0;
  LoadedMap out{m, core::Grid<std::uint8_t>(geometry_of(m, width, height)),
                core::Grid<std::uint8_t>(geometry_of(m, width, height))};
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      double colour_sum = 0.0;
      double alpha = max_value;
      for (int c = 0; c < channels; ++c) {
        const double v =
            image.depth() == CV_16U
                ? static_cast<double>(image.ptr<std::uint16_t>(row)[col * channels + c])
                : static_cast<double>(image.ptr<std::uint8_t>(row)[col * channels + c]);
        if (has_alpha && c == channels - 1) {
          alpha = v;
        } else {
          colour_sum += v;
        }
      }
      // Nav2 averages R, G and B (a grey pixel counts three times) and, in trinary mode
      // only, the transparency (max - alpha) as a fourth channel.
      double channel_sum = colour_sum * 3.0 / colour_channels;
      double channel_count = 3.0;
      if (has_alpha && m.mode == MapMode::trinary) {
        channel_sum += max_value - alpha;
        channel_count += 1.0;
      }
      const double shade = channel_sum / channel_count / max_value;
      const double occ = m.negate ? shade : 1.0 - shade;
      int occupancy = -1;  // nav_msgs/OccupancyGrid: -1 unknown, 0..100
      switch (m.mode) {
        case MapMode::trinary:
          occupancy = m.occupied_thresh < occ ? 100 : (occ < m.free_thresh ? 0 : -1);
          break;
        case MapMode::scale:
          if (alpha < max_value) {
            occupancy = -1;
          } else if (m.occupied_thresh < occ) {
            occupancy = 100;
          } else if (occ < m.free_thresh) {
            occupancy = 0;
          } else {
            occupancy = static_cast<int>(
                std::rint((occ - m.free_thresh) / (m.occupied_thresh - m.free_thresh) * 100.0));
          }
          break;
        case MapMode::raw: {
          const double value = std::round(shade * 255.0);
          occupancy = value >= 0.0 && value <= 100.0 ? static_cast<int>(value) : -1;
          break;
        }
      }
      std::uint8_t cost = core::kUnknownCost;
      if (occupancy >= 100) {
        cost = core::kLethalCost;
      } else if (occupancy >= 0) {
        // costmap_2d StaticLayer::interpretValue: scale * LETHAL_OBSTACLE, truncated.
        cost = static_cast<std::uint8_t>(static_cast<double>(occupancy) / 100.0 *
                                         static_cast<double>(core::kLethalCost));
      }
      // Image row 0 is the top; grid row 0 is the bottom (map_server).
      const core::Cell cell{col, height - 1 - row};
      out.costs.at(cell) = cost;
      out.raw.at(cell) =
          static_cast<std::uint8_t>(std::lround(colour_sum / colour_channels / max_value * 255.0));
    }
  }
  return out;
}

core::Result<core::Grid<std::uint16_t>> load_lane_mask(const std::filesystem::path& yaml_path) {
  auto meta = read_yaml(yaml_path, false);
  if (!meta) {
    return meta.error();
  }
  auto image_result = read_image(yaml_path, *meta);
  if (!image_result) {
    return image_result.error();
  }
  const cv::Mat& image = *image_result;
  const std::string file = image_path(yaml_path, *meta).string();
  if (image.depth() != CV_16U || image.channels() != 1) {
    return make_error(ErrorCode::invalid_argument,
                      yaml_path.string() + ": image: " + file +
                          ": expected a single-channel 16-bit PNG (lane directions in 0.01 deg), "
                          "got " +
                          std::to_string(image.depth() == CV_16U ? 16 : 8) + "-bit with " +
                          std::to_string(image.channels()) + " channel(s)");
  }
  core::Grid<std::uint16_t> lanes(geometry_of(*meta, image.cols, image.rows));
  for (int row = 0; row < image.rows; ++row) {
    const auto* pixels = image.ptr<std::uint16_t>(row);
    for (int col = 0; col < image.cols; ++col) {
      const std::uint16_t v = pixels[col];
      if (v > core::kMaxLanePixel && v != core::kNoLane) {
        return make_error(ErrorCode::invalid_argument,
                          yaml_path.string() + ": image: " + file + ": pixel (" +
                              std::to_string(col) + ", " + std::to_string(row) + ") = " +
                              std::to_string(v) + ", expected 0..35999 or 65535 (no lane)");
      }
      lanes.at({col, image.rows - 1 - row}) = v;
    }
  }
  return lanes;
}

std::uint8_t cost_to_pixel(std::uint8_t cost) noexcept {
  if (cost == core::kUnknownCost) {
    return 205;
  }
  if (cost >= core::kInscribedCost) {
    return 0;
  }
  return static_cast<std::uint8_t>(254 - cost);
}

namespace {

core::Status write_yaml(const std::filesystem::path& yaml_path, const MapMetadata& m) {
  std::ofstream out(yaml_path);
  if (!out) {
    return make_error(ErrorCode::io_error, yaml_path.string() + ": cannot write");
  }
  out.precision(15);
  out << "image: " << m.image.string() << "\n"
      << "mode: " << to_string(m.mode) << "\n"
      << "resolution: " << m.resolution_m << "\n"
      << "origin: [" << m.origin.x << ", " << m.origin.y << ", " << m.origin.yaw << "]\n"
      << "negate: " << (m.negate ? 1 : 0) << "\n"
      << "occupied_thresh: " << m.occupied_thresh << "\n"
      << "free_thresh: " << m.free_thresh << "\n";
  if (!out) {
    return make_error(ErrorCode::io_error, yaml_path.string() + ": write failed");
  }
  return {};
}

template <class T>
core::Status write_image(const std::filesystem::path& yaml_path, const MapMetadata& m,
                         const core::Grid<T>& grid, int cv_type) {
  if (grid.width() <= 0 || grid.height() <= 0) {
    return make_error(ErrorCode::invalid_argument, yaml_path.string() + ": empty grid");
  }
  cv::Mat image(grid.height(), grid.width(), cv_type);
  for (int row = 0; row < grid.height(); ++row) {
    auto* dst = image.ptr<T>(row);
    for (int col = 0; col < grid.width(); ++col) {
      dst[col] = grid.at({col, grid.height() - 1 - row});
    }
  }
  const auto file = image_path(yaml_path, m);
  bool written = false;
  try {
    written = cv::imwrite(file.string(), image);
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::io_error, file.string() + ": cannot write image: " + e.what());
  }
  if (!written) {
    return make_error(ErrorCode::io_error,
                      file.string() + ": cannot write image (expected a .pgm or .png name)");
  }
  return write_yaml(yaml_path, m);
}

}  // namespace

core::Status write_map(const std::filesystem::path& yaml_path, const MapMetadata& metadata,
                       const core::Grid<std::uint8_t>& pixels) {
  return write_image(yaml_path, metadata, pixels, CV_8UC1);
}

core::Status write_lane_mask(const std::filesystem::path& yaml_path, const MapMetadata& metadata,
                             const core::Grid<std::uint16_t>& lanes) {
  if (metadata.image.extension() != ".png") {
    return make_error(ErrorCode::invalid_argument,
                      yaml_path.string() +
                          ": image: expected a .png name for a 16-bit lane "
                          "mask, got '" +
                          metadata.image.string() + "'");
  }
  MapMetadata m = metadata;
  m.mode = MapMode::raw;
  return write_image(yaml_path, m, lanes, CV_16UC1);
}

}  // namespace amr::costmap
