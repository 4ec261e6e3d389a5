#include "amr/test_support/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

extern char** environ;

namespace amr::test_support {

ChildProcess::ChildProcess(std::vector<std::string> argv, const std::filesystem::path& out,
                           bool with_stdin)
    : out_(out) {
  int fds[2] = {-1, -1};
  if (with_stdin && ::pipe2(fds, O_CLOEXEC) != 0) {
    return;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  if (with_stdin) {
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);  // dup2 clears O_CLOEXEC on fd 0
  }
  std::vector<char*> args;
  for (auto& a : argv) {
    args.push_back(a.data());
  }
  args.push_back(nullptr);
  if (posix_spawnp(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) {
    pid_ = -1;
  }
  posix_spawn_file_actions_destroy(&fa);
  if (with_stdin) {
    ::close(fds[0]);
    stdin_ = fds[1];
  }
}

ChildProcess::~ChildProcess() {
  if (stdin_ >= 0) {
    ::close(stdin_);
  }
  if (pid_ > 0 && !exited_) {
    ::kill(pid_, SIGKILL);
    (void)wait_for(std::chrono::seconds(5));
  }
}

void ChildProcess::signal(int sig) const {
  if (pid_ > 0 && !exited_) {
    ::kill(pid_, sig);
  }
}

bool ChildProcess::send(const std::string& line) const {
  if (stdin_ < 0) {
    return false;
  }
  const std::string s = line + "\n";
  return ::write(stdin_, s.data(), s.size()) == static_cast<ssize_t>(s.size());
}

int ChildProcess::wait_for(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) {
    return status_;
  }
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!exited_) {
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      exited_ = true;
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      break;
    }
    if (std::chrono::steady_clock::now() > until) {
      return -1;
    }
    ::usleep(5000);
  }
  return status_;
}

std::string ChildProcess::output() const {
  std::ifstream in(out_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace amr::test_support
