#include "load_plot.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace amr::tools::fleet_load {

namespace {

struct Panel {
  const char* title;
  double (*value)(const nlohmann::json&);
  double target;  ///< <= 0: none
};

double ticket_p99(const nlohmann::json& r) {
  return r["ticket_rtt_ms"]["p99"].get<double>();
}
double relay_p99(const nlohmann::json& r) {
  return r["relay_ms"]["p99"].get<double>();
}
double cpu(const nlohmann::json& r) {
  return r["server_cpu_percent"].get<double>();
}
double kbytes(const nlohmann::json& r) {
  return r["bytes_per_s_per_robot"].get<double>() / 1e3;
}
double matched(const nlohmann::json& r) {
  return r["matched_s"].get<double>();
}
double rss(const nlohmann::json& r) {
  return r["server_rss_mb"].get<double>();
}

// The targets of the hundred-robot issue (docs/scale.md).
const Panel kPanels[] = {
    {"ticket RTT p99 [ms]", ticket_p99, 5.0}, {"pose relay p99 [ms]", relay_p99, 20.0},
    {"server CPU [% of a core]", cpu, 50.0},  {"received per robot [kB/s]", kbytes, 30.0},
    {"all matched after [s]", matched, 10.0}, {"server memory [MiB]", rss, 0.0},
};

const cv::Scalar kColours[] = {{180, 110, 40}, {40, 120, 220}, {60, 160, 60}};

std::string label(double v) {
  char b[32];
  std::snprintf(b, sizeof b, v >= 100 ? "%.0f" : v >= 10 ? "%.1f" : "%.2f", v);
  return b;
}

void draw_panel(cv::Mat& img, cv::Rect area, const Panel& p,
                const std::map<std::string, std::vector<std::pair<double, double>>>& lines,
                double max_n) {
  const int left = area.x + 60;
  const int right = area.x + area.width - 15;
  const int top = area.y + 30;
  const int base = area.y + area.height - 35;
  double max_v = p.target;
  for (const auto& [profile, pts] : lines) {
    for (const auto& [n, v] : pts) {
      max_v = std::max(max_v, v);
    }
  }
  max_v = max_v > 0.0 ? max_v * 1.1 : 1.0;
  const auto px = [&](double n) { return left + static_cast<int>((right - left) * n / max_n); };
  const auto py = [&](double v) { return base - static_cast<int>((base - top) * v / max_v); };
  cv::putText(img, p.title, {area.x + 10, area.y + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::line(img, {left, base}, {right, base}, cv::Scalar(0, 0, 0), 1);
  cv::line(img, {left, top}, {left, base}, cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 4; ++k) {
    const double v = max_v * k / 4.0;
    cv::putText(img, label(v), {area.x + 5, py(v) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  if (p.target > 0.0) {
    for (int x = left; x < right; x += 12) {
      cv::line(img, {x, py(p.target)}, {std::min(x + 6, right), py(p.target)},
               cv::Scalar(0, 0, 200), 1);
    }
  }
  int c = 0;
  for (const auto& [profile, pts] : lines) {
    const cv::Scalar colour = kColours[c++ % 3];
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const cv::Point q{px(pts[i].first), py(pts[i].second)};
      cv::circle(img, q, 3, colour, cv::FILLED, cv::LINE_AA);
      if (i > 0) {
        cv::line(img, {px(pts[i - 1].first), py(pts[i - 1].second)}, q, colour, 2, cv::LINE_AA);
      }
    }
  }
  for (const auto& [profile, pts] : lines) {
    for (const auto& [n, v] : pts) {
      cv::putText(img, std::to_string(static_cast<int>(n)), {px(n) - 8, base + 15},
                  cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    }
    break;
  }
  cv::putText(img, "robots", {right - 45, base + 30}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

}  // namespace

core::Status write_sweep_plot(const std::filesystem::path& png, const nlohmann::json& runs) {
  constexpr int kW = 420;
  constexpr int kH = 240;
  cv::Mat img(2 * kH + 30, 3 * kW, CV_8UC3, cv::Scalar(255, 255, 255));
  double max_n = 1.0;
  for (const auto& r : runs) {
    max_n = std::max(max_n, r["robots"].get<double>());
  }
  for (std::size_t k = 0; k < std::size(kPanels); ++k) {
    std::map<std::string, std::vector<std::pair<double, double>>> lines;
    for (const auto& r : runs) {
      if (r.contains("error")) {
        continue;  // a run that did not finish has no figures
      }
      lines[r["profile"].get<std::string>()].emplace_back(r["robots"].get<double>(),
                                                          kPanels[k].value(r));
    }
    const int col = static_cast<int>(k % 3);
    const int row = static_cast<int>(k / 3);
    draw_panel(img, {col * kW, row * kH, kW, kH}, kPanels[k], lines, max_n * 1.05);
  }
  // Legend: profiles by colour, the target dashed.
  int x = 10;
  std::map<std::string, int> order;
  for (const auto& r : runs) {
    order.emplace(r["profile"].get<std::string>(), 0);
  }
  int c = 0;
  for (const auto& [profile, unused] : order) {
    cv::line(img, {x, 2 * kH + 15}, {x + 20, 2 * kH + 15}, kColours[c++ % 3], 2);
    cv::putText(img, profile, {x + 25, 2 * kH + 19}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    x += 140;
  }
  cv::line(img, {x, 2 * kH + 15}, {x + 20, 2 * kH + 15}, cv::Scalar(0, 0, 200), 1);
  cv::putText(img, "target (issue: 100 robots)", {x + 25, 2 * kH + 19}, cv::FONT_HERSHEY_SIMPLEX,
              0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(png.string(), img)) {
    return core::make_error(core::ErrorCode::io_error, png.string() + ": cannot write the PNG");
  }
  return {};
}

}  // namespace amr::tools::fleet_load
