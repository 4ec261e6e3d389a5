#include <iostream>

#include "amr/costmap/mask_render.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace {

constexpr const char* kUsage =
    "usage: amr mask --spec SPEC.yaml [--prohibition OUT.yaml] [--lane OUT.yaml]\n"
    "  Renders prohibition zones (polygons) and lanes (polygons with direction_deg, or\n"
    "  polylines with width) over the spec's map into map_server mask files:\n"
    "  --prohibition: 8-bit PGM (prohibited = black) + YAML; --lane: 16-bit PNG + YAML.\n"
    "  Spec: {map: static.yaml, prohibition: [{polygon: [[x,y],...]}],\n"
    "         lanes: [{polygon: [[x,y],...], direction_deg: 90},\n"
    "                 {polyline: [[x,y],...], width: 0.8}]}\n";

int run_mask(std::span<const std::string> argv) {
  const amr::tools::Args args(argv, {"spec", "prohibition", "lane"}, {});
  amr::costmap::MaskOutputs out;
  out.prohibition_yaml = args.get_or("prohibition", "");
  out.lane_yaml = args.get_or("lane", "");
  if (out.prohibition_yaml.empty() && out.lane_yaml.empty()) {
    throw amr::tools::UsageError("give --prohibition and/or --lane");
  }
  const auto status = amr::costmap::render_mask_spec(args.required("spec"), out);
  if (!status) {
    std::cerr << "amr mask: " << status.error().message << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

AMR_REGISTER_COMMAND(mask, "render prohibition / lane masks from polygon YAML", kUsage, run_mask);
