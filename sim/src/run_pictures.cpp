#include "amr/sim/run_pictures.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "amr/core/cost_values.hpp"
#include "amr/core/lane_rule.hpp"
#include "amr/costmap/costmap_picture.hpp"

namespace amr::sim {

namespace {

// BGR colours per robot, in scenario order.
const std::array<cv::Scalar, 6> kRobotColours{cv::Scalar(200, 90, 20),  cv::Scalar(30, 140, 240),
                                              cv::Scalar(60, 170, 60),  cv::Scalar(160, 60, 160),
                                              cv::Scalar(20, 180, 200), cv::Scalar(90, 90, 90)};

}  // namespace

struct RunPictures::Impl {
  const World& world;
  int scale = 1;
  cv::Mat background;
  std::map<std::string, std::vector<cv::Point>> trails;
  std::map<std::string, std::size_t> colour_of;
  std::vector<cv::Point> contacts;
  cv::VideoWriter video;
  bool want_video = false;
  std::filesystem::path video_path;

  explicit Impl(const World& w) : world(w) {}

  cv::Point to_px(core::Vec2 p) const {
    const auto& g = world.world.costs.geometry();
    const core::Vec2 c = g.world_to_grid(p);
    return {static_cast<int>(std::lround(c.x * scale)),
            static_cast<int>(std::lround((g.height - c.y) * scale))};
  }

  void draw_background() {
    const auto& costs = world.world.costs;
    const int w = costs.width();
    const int h = costs.height();
    scale = std::max(1, 900 / std::max(w, h));
    cv::Mat img(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::uint8_t c = costs.at({x, y});
        cv::Vec3b px = c >= core::kInscribedCost && c != core::kUnknownCost ? cv::Vec3b(40, 40, 40)
                       : c == core::kUnknownCost ? cv::Vec3b(150, 140, 140)
                                                 : cv::Vec3b(250, 250, 250);
        if (world.lanes && world.lanes->size() == costs.size() && c < core::kInscribedCost) {
          const std::uint16_t lane = world.lanes->at({x, y});
          if (lane <= core::kMaxLanePixel) {
            const auto tint = costmap::hue(lane * 0.01);
            px = cv::Vec3b(static_cast<std::uint8_t>((px[0] + tint[2]) / 2),
                           static_cast<std::uint8_t>((px[1] + tint[1]) / 2),
                           static_cast<std::uint8_t>((px[2] + tint[0]) / 2));
          }
        }
        if (world.prohibition && world.prohibition->size() == costs.size() &&
            world.prohibition->at({x, y}) >= core::kLethalCost && c < core::kInscribedCost) {
          px = cv::Vec3b(170, 170, 255);
        }
        img.at<cv::Vec3b>(h - 1 - y, x) = px;
      }
    }
    cv::resize(img, background, cv::Size(w * scale, h * scale), 0, 0, cv::INTER_NEAREST);
    for (const auto& r : world.regions) {
      std::vector<cv::Point> pts;
      for (const auto& v : r.hull.vertices()) {
        pts.push_back(to_px(v));
      }
      cv::Mat overlay = background.clone();
      cv::fillConvexPoly(overlay, pts, cv::Scalar(80, 220, 240));
      cv::addWeighted(overlay, 0.35, background, 0.65, 0.0, background);
      cv::polylines(background, pts, true, cv::Scalar(0, 170, 220), 2);
      cv::putText(background, r.id, pts.front() + cv::Point(4, -6), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar(0, 120, 170), 1);
    }
  }

  cv::Scalar colour(const std::string& id) {
    const auto [it, inserted] = colour_of.try_emplace(id, colour_of.size());
    return kRobotColours[it->second % kRobotColours.size()];
  }

  void draw_trails(cv::Mat& img) {
    for (const auto& [id, pts] : trails) {
      if (pts.size() > 1) {
        cv::polylines(img, pts, false, colour(id), 2, cv::LINE_AA);
      }
    }
    for (const auto& p : contacts) {
      cv::drawMarker(img, p, cv::Scalar(0, 0, 230), cv::MARKER_TILTED_CROSS, 14, 3);
    }
  }

  void draw_robot(cv::Mat& img, const std::string& id, const core::Pose2& pose, double radius,
                  const std::string& label) {
    const cv::Point c = to_px(pose.position());
    const int r = static_cast<int>(std::lround(radius / world.world.costs.resolution_m() * scale));
    cv::circle(img, c, r, colour(id), 2, cv::LINE_AA);
    const cv::Point tip =
        to_px({pose.x + radius * std::cos(pose.yaw), pose.y + radius * std::sin(pose.yaw)});
    cv::line(img, c, tip, colour(id), 2, cv::LINE_AA);
    cv::putText(img, label, c + cv::Point(r + 3, -r), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour(id), 1,
                cv::LINE_AA);
  }
};

RunPictures::RunPictures(const World& world, const std::filesystem::path& out_dir, bool video)
    : impl_(std::make_unique<Impl>(world)) {
  impl_->draw_background();
  impl_->want_video = video;
  impl_->video_path = out_dir / "run.avi";
}

RunPictures::~RunPictures() {
  close_video();
}

void RunPictures::record(double, const std::vector<RobotSample>& robots) {
  const auto& world = impl_->world.world.costs;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const RobotSample& r = robots[i];
    auto& trail = impl_->trails[r.id];
    const cv::Point p = impl_->to_px(r.pose.position());
    if (trail.empty() || cv::norm(trail.back() - p) >= 2.0) {
      trail.push_back(p);
    }
    std::vector<cv::Point> hits;
    if (MetricsRecorder::touches_world(world, r.pose.position(), r.radius_m)) {
      hits.push_back(p);
    }
    for (std::size_t j = i + 1; j < robots.size(); ++j) {
      const RobotSample& o = robots[j];
      if (std::hypot(r.pose.x - o.pose.x, r.pose.y - o.pose.y) < r.radius_m + o.radius_m) {
        hits.push_back(impl_->to_px({(r.pose.x + o.pose.x) / 2, (r.pose.y + o.pose.y) / 2}));
      }
    }
    for (const auto& h : hits) {
      const bool known = std::any_of(impl_->contacts.begin(), impl_->contacts.end(),
                                     [&](const cv::Point& c) { return cv::norm(c - h) < 10.0; });
      if (!known) {
        impl_->contacts.push_back(h);
      }
    }
  }
}

void RunPictures::frame(double t_s, const std::vector<RobotView>& robots) {
  if (!impl_->want_video) {
    return;
  }
  cv::Mat img = impl_->background.clone();
  impl_->draw_trails(img);
  for (const auto& r : robots) {
    impl_->draw_robot(img, r.id, r.pose, r.radius_m,
                      r.id + " " + r.state + (r.waiting_for.empty() ? "" : " " + r.waiting_for));
  }
  cv::putText(img, "t = " + std::to_string(static_cast<int>(t_s)) + " s", {8, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!impl_->video.isOpened()) {
    // 10 frames per second of a 5-per-second sampling: the video runs at twice real time.
    impl_->video.open(impl_->video_path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                      img.size());
    if (!impl_->video.isOpened()) {
      impl_->want_video = false;
      return;
    }
  }
  impl_->video.write(img);
}

core::Status RunPictures::write_final(const std::filesystem::path& file, const Metrics& metrics) {
  cv::Mat img = impl_->background.clone();
  impl_->draw_trails(img);
  int line = 0;
  for (const auto& [id, trail] : impl_->trails) {
    if (!trail.empty()) {
      cv::circle(img, trail.front(), 5, impl_->colour(id), cv::FILLED);
      cv::rectangle(img, trail.back() - cv::Point(5, 5), trail.back() + cv::Point(5, 5),
                    impl_->colour(id), cv::FILLED);
    }
    const auto m = metrics.robots.find(id);
    std::string text = id;
    if (m != metrics.robots.end()) {
      text += m->second.reached ? " reached" : " not reached";
    }
    cv::putText(img, text, {8, 20 + 18 * line++}, cv::FONT_HERSHEY_SIMPLEX, 0.5, impl_->colour(id),
                1, cv::LINE_AA);
  }
  cv::putText(img, metrics.scenario + ": collisions " + std::to_string(metrics.collisions),
              {8, 20 + 18 * line}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  if (!cv::imwrite(file.string(), img)) {
    return core::make_error(core::ErrorCode::io_error, file.string() + ": cannot write");
  }
  return {};
}

void RunPictures::close_video() {
  if (impl_ && impl_->video.isOpened()) {
    impl_->video.release();
  }
}

}  // namespace amr::sim
