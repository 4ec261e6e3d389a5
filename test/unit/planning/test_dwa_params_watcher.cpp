#include "amr/planning/dwa_params_watcher.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "amr/config/config_error.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::planning {
namespace {

using test_support::TempDir;

std::string params_text(double max_vel_x, int samples) {
  return "max_vel_x: " + std::to_string(max_vel_x) + "\nvx_samples: " + std::to_string(samples) +
         "\nvth_samples: " + std::to_string(samples) + "\ncritics:\n  path_distance_bias: 16.0\n";
}

TEST(DwaParamsWatcher, LoadsTheShippedFile) {
  DwaParamsWatcher watcher(test_support::source_dir() / "config" / "dwa.yaml");
  const config::DwaConfig p = watcher.current();
  EXPECT_EQ(watcher.version(), 1U);
  EXPECT_EQ(p.vx_samples, 20);
  EXPECT_DOUBLE_EQ(p.sim_time, 1.7);
  EXPECT_DOUBLE_EQ(p.critics.path_distance_bias, 32.0);
}

TEST(DwaParamsWatcher, AcceptsASectionCopiedOutOfRobotYaml) {
  TempDir dir;
  const auto file =
      dir.write("dwa.yaml", "dwa:\n  max_vel_x: 0.4\n  critics: {goal_align_scale: 3}\n");
  DwaParamsWatcher watcher(file);
  EXPECT_DOUBLE_EQ(watcher.current().max_vel_x, 0.4);
  EXPECT_DOUBLE_EQ(watcher.current().critics.goal_align_scale, 3.0);
}

TEST(DwaParamsWatcher, ReloadsAGoodFile) {
  TempDir dir;
  const auto file = dir.write("dwa.yaml", params_text(0.5, 20));
  DwaParamsWatcher watcher(file);
  std::uint64_t seen = watcher.version();
  config::DwaConfig in_use = watcher.current();
  EXPECT_FALSE(watcher.fetch_if_newer(seen, in_use));
  dir.write("dwa.yaml", params_text(0.3, 12));
  ASSERT_TRUE(watcher.reload_now().ok());
  EXPECT_EQ(watcher.version(), 2U);
  ASSERT_TRUE(watcher.fetch_if_newer(seen, in_use));
  EXPECT_DOUBLE_EQ(in_use.max_vel_x, 0.3);
  EXPECT_EQ(in_use.vx_samples, 12);
  EXPECT_DOUBLE_EQ(in_use.critics.path_distance_bias, 16.0);
  EXPECT_TRUE(watcher.last_error().empty());
}

TEST(DwaParamsWatcherFailures, KeepsTheRunningValuesOnABadFile) {
  TempDir dir;
  const auto file = dir.write("dwa.yaml", params_text(0.3, 12));
  DwaParamsWatcher watcher(file);
  DwaReloadReport last;
  int reports = 0;
  watcher.set_listener([&](const DwaReloadReport& r) {
    last = r;
    ++reports;
  });
  dir.write("dwa.yaml", "max_vel_x: fast\nvx_samples: 0\nsim_tme: 1.0\n");
  const core::Status status = watcher.reload_now();
  ASSERT_FALSE(status.ok());
  const std::string& msg = status.error().message;
  EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("max_vel_x"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected a number"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"fast\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("vx_samples"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sim_tme"), std::string::npos) << msg;  // unknown keys are errors
  EXPECT_EQ(watcher.version(), 1U);
  EXPECT_DOUBLE_EQ(watcher.current().max_vel_x, 0.3);
  EXPECT_EQ(watcher.current().vx_samples, 12);
  EXPECT_EQ(reports, 1);
  EXPECT_FALSE(last.ok);
  EXPECT_EQ(last.message, watcher.last_error());

  // Cross-field check and not-YAML, then a missing file: still the old values.
  dir.write("dwa.yaml", "max_vel_x: 0.2\nmin_vel_x: 0.4\n");
  EXPECT_FALSE(watcher.reload_now().ok());
  EXPECT_NE(watcher.last_error().find("min_vel_x"), std::string::npos);
  dir.write("dwa.yaml", "max_vel_x: [0.2\n");
  EXPECT_FALSE(watcher.reload_now().ok());
  EXPECT_NE(watcher.last_error().find("not valid YAML"), std::string::npos);
  std::filesystem::remove(file);
  EXPECT_FALSE(watcher.reload_now().ok());
  EXPECT_NE(watcher.last_error().find("cannot open"), std::string::npos);
  EXPECT_DOUBLE_EQ(watcher.current().max_vel_x, 0.3);

  // Fixed again: accepted, error cleared.
  dir.write("dwa.yaml", params_text(0.25, 8));
  EXPECT_TRUE(watcher.reload_now().ok());
  EXPECT_DOUBLE_EQ(watcher.current().max_vel_x, 0.25);
  EXPECT_TRUE(watcher.last_error().empty());
  EXPECT_TRUE(last.ok);
  EXPECT_EQ(last.version, 2U);
}

TEST(DwaParamsWatcherFailures, ABadFileAtStartUpThrows) {
  TempDir dir;
  const auto file = dir.write("dwa.yaml", "acc_lim_x: -1\n");
  EXPECT_THROW(DwaParamsWatcher{file}, config::ConfigError);
}

TEST(DwaParamsWatcher, PollReloadsOnlyOnChangeOrRequest) {
  TempDir dir;
  const auto file = dir.write("dwa.yaml", params_text(0.5, 20));
  DwaParamsWatcher watcher(file);
  EXPECT_FALSE(watcher.poll());
  dir.write("dwa.yaml", params_text(0.45, 200));  // different size: always a new stamp
  EXPECT_FALSE(watcher.poll());  // changed: waits one poll for the writer to finish
  EXPECT_TRUE(watcher.poll());
  EXPECT_DOUBLE_EQ(watcher.current().max_vel_x, 0.45);
  EXPECT_FALSE(watcher.poll());
  watcher.request_reload();  // what the SIGHUP handler does
  EXPECT_TRUE(watcher.poll());
  EXPECT_EQ(watcher.version(), 3U);
  EXPECT_FALSE(watcher.poll());
}

TEST(DwaParamsWatcher, WatcherThreadSwapsWhileAPlannerReads) {
  TempDir dir;
  const auto file = dir.write("dwa.yaml", params_text(0.1, 10));
  DwaParamsWatcher watcher(file);
  std::atomic<bool> done{false};
  std::atomic<int> torn{0};
  std::atomic<std::uint64_t> cycles{0};
  std::thread planner([&] {
    std::uint64_t seen = 0;
    config::DwaConfig p;
    while (!done.load(std::memory_order_acquire)) {
      watcher.fetch_if_newer(seen, p);
      // Each file keeps max_vel_x * 100 == vx_samples == vth_samples: a torn read breaks it.
      if (static_cast<int>(std::lround(p.max_vel_x * 100.0)) != p.vx_samples ||
          p.vx_samples != p.vth_samples) {
        torn.fetch_add(1);
      }
      cycles.fetch_add(1, std::memory_order_relaxed);
    }
  });
  watcher.start(std::chrono::milliseconds(5));
  for (int k = 11; k <= 15; ++k) {
    // Written aside and renamed over the file, as editors and deployment tools do.
    const auto tmp = dir.write("dwa.yaml.new", params_text(k / 100.0, k));
    std::filesystem::rename(tmp, file);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::lround(watcher.current().max_vel_x * 100.0) != k &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ASSERT_EQ(watcher.current().vx_samples, k);
  }
  watcher.stop();
  done.store(true, std::memory_order_release);
  planner.join();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_GT(cycles.load(), 0U);
  EXPECT_GE(watcher.version(), 6U);
}

}  // namespace
}  // namespace amr::planning
