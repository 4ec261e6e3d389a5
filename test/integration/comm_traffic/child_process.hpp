#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace amr::test {

/// A child process whose stdout (and with `merge_stderr` its stderr) is collected line by
/// line. Killed (SIGKILL) when destroyed.
class ChildProcess {
 public:
  explicit ChildProcess(std::vector<std::string> argv, bool merge_stderr = false) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      return;
    }
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], STDOUT_FILENO);
      if (merge_stderr) {
        ::dup2(fds[1], STDERR_FILENO);
      }
      std::vector<char*> args;
      for (auto& a : argv) {
        args.push_back(a.data());
      }
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
    reader_ = std::thread([this] { read_loop(); });
  }
  ~ChildProcess() {
    kill(SIGKILL);
    if (reader_.joinable()) {
      reader_.join();
    }
    if (fd_ >= 0) {
      ::close(fd_);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Sends `sig` and leaves the child running (SIGHUP, SIGUSR1, ...).
  void signal(int sig) const {
    if (pid_ > 0) {
      ::kill(pid_, sig);
    }
  }
  /// Sends `sig` and reaps the child (only this child, by its pid).
  void kill(int sig) {
    if (pid_ > 0) {
      ::kill(pid_, sig);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
    }
  }
  /// Sends `sig` and waits up to `timeout` for the child to exit; then SIGKILL. Returns the
  /// waitpid status (WIFEXITED / WEXITSTATUS), -1 when it had to be killed or was gone.
  int signal_and_wait(int sig, std::chrono::milliseconds timeout) {
    if (pid_ <= 0) {
      return -1;
    }
    ::kill(pid_, sig);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return status;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill(SIGKILL);
    return -1;
  }
  /// Waits up to `timeout` for the child to exit on its own; the waitpid status, or -1.
  int wait_exit(std::chrono::milliseconds timeout) { return signal_and_wait(0, timeout); }
  /// True once a line equal to `line` (or starting with it, when prefix) was printed.
  bool wait_line(const std::string& line, std::chrono::milliseconds timeout, bool prefix = false) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return index_of(line, prefix) >= 0; });
  }
  /// Index of the first matching line, -1 if none yet.
  int index_of(const std::string& line, bool prefix = false) const {
    for (std::size_t i = 0; i < lines_.size(); ++i) {
      if (prefix ? lines_[i].rfind(line, 0) == 0 : lines_[i] == line) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }
  std::vector<std::string> lines() const {
    std::lock_guard lock(mutex_);
    return lines_;
  }
  /// Wall time [ns] at which the first matching line was read, or -1.
  std::int64_t time_of(const std::string& line) const {
    std::lock_guard lock(mutex_);
    const int i = index_of(line);
    return i < 0 ? -1 : times_[static_cast<std::size_t>(i)];
  }

 private:
  void read_loop() {
    std::string partial;
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n <= 0) {
        return;
      }
      partial.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = partial.find('\n')) != std::string::npos) {
        std::lock_guard lock(mutex_);
        lines_.push_back(partial.substr(0, nl));
        times_.push_back(std::chrono::steady_clock::now().time_since_epoch().count());
        partial.erase(0, nl + 1);
        cv_.notify_all();
      }
    }
  }

  pid_t pid_ = -1;
  int fd_ = -1;
  std::thread reader_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::string> lines_;
  std::vector<std::int64_t> times_;
};

}  // namespace amr::test
