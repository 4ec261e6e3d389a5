#include "amr/planning/dwa_params_watcher.hpp"

#include <sys/stat.h>

#include <utility>

namespace amr::planning {

DwaParamsWatcher::DwaParamsWatcher(std::filesystem::path file)
    : file_(std::move(file)), params_(config::load_dwa_file(file_)) {
  stamp_ = stamp_now();
}

DwaParamsWatcher::~DwaParamsWatcher() {
  stop();
}

bool DwaParamsWatcher::fetch_if_newer(std::uint64_t& seen, config::DwaConfig& out) const noexcept {
  const std::uint64_t v = version();
  if (v == seen) {
    return false;
  }
  out = params_.read();
  seen = v;
  return true;
}

DwaParamsWatcher::Stamp DwaParamsWatcher::stamp_now() const noexcept {
  struct stat st {};
  if (::stat(file_.c_str(), &st) != 0) {
    return {};
  }
  Stamp s;
  s.mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 +
               static_cast<std::int64_t>(st.st_mtim.tv_nsec);
  s.size = static_cast<std::int64_t>(st.st_size);
  s.inode = static_cast<std::uint64_t>(st.st_ino);
  return s;
}

core::Status DwaParamsWatcher::reload_locked() {
  stamp_ = stamp_now();
  auto loaded = config::try_load_dwa_file(file_);
  DwaReloadReport report;
  core::Status status;
  if (loaded.ok()) {
    params_.write(loaded.value());
    version_.fetch_add(1, std::memory_order_acq_rel);
    last_error_.clear();
    report.ok = true;
  } else {
    last_error_ = "rejected, keeping the running DWA parameters: " + loaded.error().message;
    report.message = last_error_;
    status = core::make_error(loaded.error().code, last_error_);
  }
  report.version = version();
  if (listener_) {
    listener_(report);
  }
  return status;
}

core::Status DwaParamsWatcher::reload_now() {
  const std::lock_guard lock(reload_mutex_);
  requested_.store(false, std::memory_order_relaxed);
  return reload_locked();
}

bool DwaParamsWatcher::poll() {
  const std::lock_guard lock(reload_mutex_);
  const bool requested = requested_.exchange(false, std::memory_order_acq_rel);
  const Stamp now = stamp_now();
  if (!requested && now == stamp_) {
    return false;
  }
  // Debounce: a file still being written (editor saving in place) changes between polls;
  // reload once its stamp held still for one poll. Requests skip the wait.
  if (!requested && !(now == settling_)) {
    settling_ = now;
    return false;
  }
  (void)reload_locked();
  return true;
}

void DwaParamsWatcher::start(std::chrono::milliseconds period) {
  stop();
  {
    const std::lock_guard lock(thread_mutex_);
    stopping_ = false;
  }
  thread_ = std::thread([this, period] {
    std::unique_lock lock(thread_mutex_);
    while (!stopping_) {
      lock.unlock();
      poll();
      lock.lock();
      wake_.wait_for(lock, period, [this] { return stopping_; });
    }
  });
}

void DwaParamsWatcher::stop() {
  {
    const std::lock_guard lock(thread_mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  }
}

void DwaParamsWatcher::set_listener(Listener listener) {
  const std::lock_guard lock(reload_mutex_);
  listener_ = std::move(listener);
}

std::string DwaParamsWatcher::last_error() const {
  const std::lock_guard lock(reload_mutex_);
  return last_error_;
}

}  // namespace amr::planning
