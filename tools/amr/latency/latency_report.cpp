#include "latency/latency_report.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace amr::tools {

namespace fs = std::filesystem;

void write_csv(const fs::path& path, const std::vector<double>& samples) {
  std::ofstream out(path);
  out << "end_to_end_ms\n";
  for (const double v : samples) {
    out << v << "\n";
  }
  if (!out) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

void write_histogram(const fs::path& path, const std::string& title,
                     const std::vector<double>& samples, const comm::LatencyStats& raw) {
  constexpr int kW = 900, kH = 480, kLeft = 70, kRight = 50, kTop = 50, kBottom = 60;
  constexpr int kBins = 50;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const double hi = std::max(1e-3, *std::max_element(samples.begin(), samples.end())) * 1.05;
  std::vector<int> bins(kBins, 0);
  for (const double v : samples) {
    bins[static_cast<std::size_t>(std::clamp(static_cast<int>(v / hi * kBins), 0, kBins - 1))]++;
  }
  const int top = std::max(1, *std::max_element(bins.begin(), bins.end()));
  const double px_per_ms = (kW - kLeft - kRight) / hi;
  const int base = kH - kBottom;
  for (int b = 0; b < kBins; ++b) {
    const int x0 = kLeft + b * (kW - kLeft - kRight) / kBins;
    const int x1 = kLeft + (b + 1) * (kW - kLeft - kRight) / kBins - 1;
    const int y = base - bins[static_cast<std::size_t>(b)] * (base - kTop) / top;
    cv::rectangle(img, {x0, y}, {x1, base}, cv::Scalar(180, 110, 40), cv::FILLED);
  }
  cv::line(img, {kLeft, base}, {kW - kRight, base}, cv::Scalar(0, 0, 0), 1);
  cv::line(img, {kLeft, kTop}, {kLeft, base}, cv::Scalar(0, 0, 0), 1);
  for (int t = 0; t <= 5; ++t) {
    const double ms = hi * t / 5.0;
    const int x = kLeft + static_cast<int>(ms * px_per_ms);
    cv::line(img, {x, base}, {x, base + 5}, cv::Scalar(0, 0, 0), 1);
    char label[32];
    std::snprintf(label, sizeof label, "%.2f", ms);
    cv::putText(img, label, {x - 18, base + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(img, "end-to-end latency [ms]", {kW / 2 - 90, kH - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, std::to_string(top), {10, kTop + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, title, {kLeft, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  auto mark = [&](double ms, const char* name, const cv::Scalar& colour, int row) {
    const int x = kLeft + static_cast<int>(std::min(ms, hi) * px_per_ms);
    cv::line(img, {x, kTop}, {x, base}, colour, 2);
    cv::putText(img, name, {x + 4, kTop + 14 + 18 * row}, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1,
                cv::LINE_AA);
  };
  mark(raw.p50_ms, "raw DDS p50", cv::Scalar(40, 160, 40), 0);
  mark(raw.p99_ms, "raw DDS p99", cv::Scalar(40, 40, 200), 1);
  if (!cv::imwrite(path.string(), img)) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

}  // namespace amr::tools
