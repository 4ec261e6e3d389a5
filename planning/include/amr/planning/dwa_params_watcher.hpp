#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "amr/config/dwa_config.hpp"
#include "amr/core/result.hpp"
#include "amr/core/seqlock.hpp"

namespace amr::planning {

/// Outcome of one reload attempt, handed to the listener.
struct DwaReloadReport {
  bool ok = false;
  std::uint64_t version = 0;  ///< parameter set in force after the attempt
  std::string message;        ///< on failure: every problem (file, key, expected, got)
};

/// Keeps the DWA parameters of config/dwa.yaml live: re-reads the file when it changes (mtime,
/// size or inode, checked by poll() or the watcher thread) or on request (the executable's
/// SIGHUP handler calls request_reload()), validates it with the same loader as start-up, and
/// publishes the new set atomically. An invalid file is reported and the running set stays.
///
/// The planner thread reads with current() / fetch_if_newer(): lock-free and allocation-free
/// (a core::SeqLock), so it picks up a new set at its next cycle and never waits on the
/// reloader. Reloads are serialised among themselves by a mutex the planner never takes.
class DwaParamsWatcher {
 public:
  using Listener = std::function<void(const DwaReloadReport&)>;

  /// Loads the file once (start-up: throws config::ConfigError when it is invalid).
  explicit DwaParamsWatcher(std::filesystem::path file);
  ~DwaParamsWatcher();
  DwaParamsWatcher(const DwaParamsWatcher&) = delete;
  DwaParamsWatcher& operator=(const DwaParamsWatcher&) = delete;

  const std::filesystem::path& file() const noexcept { return file_; }

  /// Lock-free, no allocation (planner thread).
  config::DwaConfig current() const noexcept { return params_.read(); }
  /// Number of parameter sets published so far (1 after construction).
  std::uint64_t version() const noexcept { return version_.load(std::memory_order_acquire); }
  /// Copies the current set into `out` when its version differs from `seen` (updated).
  /// Lock-free, no allocation: the planner calls this at the start of each cycle.
  bool fetch_if_newer(std::uint64_t& seen, config::DwaConfig& out) const noexcept;

  /// Re-reads the file now (any thread). The error names file, key, expected and got.
  core::Status reload_now();
  /// Async-signal-safe: the next poll() reloads even if the file did not change.
  void request_reload() noexcept { requested_.store(true, std::memory_order_release); }
  /// Reloads when a reload was requested, or when the file changed and its stamp then held
  /// still until this poll (so a half-written file is not read); true when it tried.
  bool poll();

  /// Starts a thread that calls poll() every `period`. Stopped by stop() or the destructor.
  void start(std::chrono::milliseconds period);
  void stop();

  /// Called after every reload attempt, from the thread that made it.
  void set_listener(Listener listener);
  /// The message of the last failed reload; empty after a successful one.
  std::string last_error() const;

 private:
  struct Stamp {
    std::int64_t mtime_ns = -1;
    std::int64_t size = -1;
    std::uint64_t inode = 0;
    friend bool operator==(const Stamp&, const Stamp&) = default;
  };
  Stamp stamp_now() const noexcept;
  core::Status reload_locked();

  std::filesystem::path file_;
  core::SeqLock<config::DwaConfig> params_;
  std::atomic<std::uint64_t> version_{1};
  std::atomic<bool> requested_{false};

  mutable std::mutex reload_mutex_;  ///< reloaders only; guards stamp_, last_error_, listener_
  Stamp stamp_{};
  Stamp settling_{};  ///< a changed stamp seen by the last poll, not yet reloaded
  std::string last_error_;
  Listener listener_;

  std::mutex thread_mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace amr::planning
