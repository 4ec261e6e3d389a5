#pragma once
// Child processes for multi-process tests: argv spawned through PATH, stdout + stderr into a
// file, optionally a pipe to stdin; killed (SIGKILL) and reaped on destruction.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace amr::test_support {

class ChildProcess {
 public:
  /// Starts argv[0] (searched in PATH) with its output in `out`; started() says whether it did.
  ChildProcess(std::vector<std::string> argv, const std::filesystem::path& out,
               bool with_stdin = false);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  /// Sends `sig` while the child runs (never to a reaped pid).
  void signal(int sig) const;
  /// Writes one line to the child's stdin; false if it is closed or gone.
  bool send(const std::string& line) const;
  /// Exit status, 128 + signal when killed, or -1 if still running after `timeout`.
  int wait_for(std::chrono::milliseconds timeout);
  /// Everything the child wrote so far.
  std::string output() const;

 private:
  pid_t pid_ = -1;
  int stdin_ = -1;
  std::filesystem::path out_;
  bool exited_ = false;
  int status_ = -1;
};

}  // namespace amr::test_support
