#include "amr/config/regions_config.hpp"

#include <array>
#include <set>

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

std::vector<core::Region> read_regions(const YAML::Node& list, double default_margin_m,
                                       IssueSink& sink, const std::string& key_path) {
  std::vector<core::Region> regions;
  if (!list.IsDefined() || list.IsNull()) {
    return regions;
  }
  if (!list.IsSequence()) {
    sink.add(key_path, "expected a list of regions, got " + describe_node(list),
             MapReader::line_of(list));
    return regions;
  }
  std::set<std::string> ids;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = key_path + "[" + std::to_string(i) + "]";
    MapReader r(list[i], path, sink);
    std::string id;
    std::vector<std::array<double, 2>> vertices;
    std::vector<std::array<double, 2>> waits;
    double margin = default_margin_m;
    r.required("id", id).required("polygon", vertices).field("margin", margin, at_least(0.0));
    r.field("wait_points", waits);
    if (r.has("id") && id.empty()) {
      r.report("id", "expected a non-empty region id");
    }
    if (!id.empty() && !ids.insert(id).second) {
      r.report("id", "expected a unique region id, got '" + id + "' again");
    }
    std::vector<core::Vec2> points;
    for (const auto& v : vertices) {
      points.push_back({v[0], v[1]});
    }
    auto hull = core::ConvexPolygon::from_points(points);
    if (r.has("polygon") && !vertices.empty() && !hull.ok()) {
      r.report("polygon", "expected at least 3 vertices spanning an area: " + hull.error().message);
    } else if (r.has("polygon") && vertices.empty() && list[i]["polygon"].IsSequence()) {
      r.report("polygon", "expected at least 3 vertices, got none");
    }
    r.finish();
    if (hull.ok() && !id.empty()) {
      core::Region region{id, std::move(hull.value()), margin, {}};
      for (const auto& w : waits) {
        region.wait_points.push_back({w[0], w[1]});
      }
      regions.push_back(std::move(region));
    }
  }
  return regions;
}

std::vector<core::Region> load_regions_file(const std::filesystem::path& path,
                                            double default_margin_m) {
  IssueSink sink(path.string());
  std::vector<core::Region> regions;
  try {
    const YAML::Node root = YAML::LoadFile(path.string());
    if (root.IsMap()) {
      MapReader r(root, "", sink);
      regions = read_regions(r.raw("regions"), default_margin_m, sink);
      r.finish();
    } else {
      regions = read_regions(root, default_margin_m, sink);
    }
  } catch (const YAML::BadFile&) {
    sink.add("", "cannot open file", 0);
  } catch (const YAML::ParserException& e) {
    sink.add("", "not valid YAML: " + e.msg, e.mark.line + 1);
  }
  sink.throw_if_any();
  return regions;
}

}  // namespace amr::config
