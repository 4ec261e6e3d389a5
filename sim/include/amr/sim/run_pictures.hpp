#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "amr/core/result.hpp"
#include "amr/sim/metrics.hpp"
#include "amr/sim/world.hpp"

namespace amr::sim {

struct RobotView {
  std::string id;
  core::Pose2 pose;
  double radius_m = 0.3;
  std::string state;
  std::string waiting_for;
};

/// The pictures of a run: `final.png` (world, lanes, regions, prohibited areas, each robot's
/// trajectory in its own colour, collisions marked) and the video `run.avi` (MJPEG).
class RunPictures {
 public:
  RunPictures(const World& world, const std::filesystem::path& out_dir, bool video);
  ~RunPictures();
  RunPictures(const RunPictures&) = delete;
  RunPictures& operator=(const RunPictures&) = delete;

  /// Every metrics step: trails and contacts.
  void record(double t_s, const std::vector<RobotSample>& robots);
  /// A video frame.
  void frame(double t_s, const std::vector<RobotView>& robots);
  core::Status write_final(const std::filesystem::path& file, const Metrics& metrics);
  void close_video();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amr::sim
