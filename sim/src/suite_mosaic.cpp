#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "amr/sim/fleet_suite.hpp"

namespace amr::sim {

namespace {

constexpr int kTileW = 320;  // [px] a final frame scaled into this box
constexpr int kTileH = 240;
constexpr int kLabelH = 22;  // [px] the name bar under each tile
constexpr int kColumns = 6;

}  // namespace

core::Status write_mosaic(const std::vector<MosaicTile>& tiles, const std::filesystem::path& out) {
  if (tiles.empty()) {
    return core::make_error(core::ErrorCode::invalid_argument, "mosaic: no scenarios");
  }
  const int columns = std::min<int>(kColumns, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
  cv::Mat mosaic(rows * (kTileH + kLabelH), columns * kTileW, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const int col = static_cast<int>(i) % columns;
    const int row = static_cast<int>(i) / columns;
    const cv::Rect cell(col * kTileW, row * (kTileH + kLabelH), kTileW, kTileH);
    std::error_code ec;
    const cv::Mat frame = std::filesystem::exists(tiles[i].final_png, ec)
                              ? cv::imread(tiles[i].final_png.string(), cv::IMREAD_COLOR)
                              : cv::Mat();
    if (frame.empty()) {
      mosaic(cell).setTo(cv::Scalar(200, 200, 200));
    } else {
      const double s = std::min(static_cast<double>(kTileW - 4) / frame.cols,
                                static_cast<double>(kTileH - 4) / frame.rows);
      cv::Mat scaled;
      cv::resize(frame, scaled,
                 cv::Size(std::max(1, static_cast<int>(frame.cols * s)),
                          std::max(1, static_cast<int>(frame.rows * s))),
                 0, 0, cv::INTER_AREA);
      const cv::Rect at(cell.x + (kTileW - scaled.cols) / 2, cell.y + (kTileH - scaled.rows) / 2,
                        scaled.cols, scaled.rows);
      scaled.copyTo(mosaic(at));
    }
    const cv::Rect bar(cell.x, cell.y + kTileH, kTileW, kLabelH);
    mosaic(bar).setTo(tiles[i].ok ? cv::Scalar(90, 170, 60) : cv::Scalar(60, 60, 210));  // BGR
    cv::putText(mosaic, tiles[i].label, {bar.x + 4, bar.y + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    cv::rectangle(mosaic, cell, cv::Scalar(160, 160, 160));
  }
  if (!cv::imwrite(out.string(), mosaic)) {
    return core::make_error(core::ErrorCode::io_error, out.string() + ": cannot write the mosaic");
  }
  return {};
}

}  // namespace amr::sim
