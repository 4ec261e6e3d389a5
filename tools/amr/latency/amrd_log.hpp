#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

// `amr latency --robot amrd`: what the amrd child's costmap probe logged.
namespace amr::tools {

/// One `amrd: costmap probe: snapshot V at T ns: C0 C1 ...` line: the wall-clock time at
/// which amrd's probe thread read a new local snapshot, and the costs at the probe points.
struct ProbeLine {
  std::int64_t wall_ns = 0;
  std::vector<int> costs;
};

/// Parses a probe line; false for any other line.
inline bool parse_probe_line(const std::string& line, ProbeLine& out) {
  static constexpr const char* kPrefix = "amrd: costmap probe: snapshot ";
  if (line.rfind(kPrefix, 0) != 0) {
    return false;
  }
  unsigned long long version = 0;
  long long wall = 0;
  if (std::sscanf(line.c_str() + std::char_traits<char>::length(kPrefix),
                  "%llu at %lld ns:", &version, &wall) != 2) {
    return false;
  }
  const auto colon = line.find("ns:");
  if (colon == std::string::npos) {
    return false;
  }
  std::istringstream in(line.substr(colon + 3));
  out.wall_ns = wall;
  out.costs.clear();
  for (int c = 0; in >> c;) {
    out.costs.push_back(c);
  }
  return !out.costs.empty();
}

/// Follows the amrd child's log file on its own thread (a 1 ms poll: the times come from
/// amrd's own stamps, so the tool's reading delay is not measured) and keeps every probe
/// line in order.
class ProbeLog {
 public:
  explicit ProbeLog(std::filesystem::path file)
      : file_(std::move(file)), reader_([this] { follow(); }) {}
  ~ProbeLog() {
    stop_ = true;
    reader_.join();
  }
  ProbeLog(const ProbeLog&) = delete;
  ProbeLog& operator=(const ProbeLog&) = delete;

  std::size_t size() const {
    const std::lock_guard lock(mutex_);
    return lines_.size();
  }
  ProbeLine at(std::size_t i) const {
    const std::lock_guard lock(mutex_);
    return lines_.at(i);
  }
  bool saw(const std::string& text) const {
    const std::lock_guard lock(mutex_);
    return other_.find(text) != std::string::npos;
  }

 private:
  void follow() {
    std::ifstream in;
    std::string partial;
    while (!stop_) {
      if (!in.is_open()) {
        in.open(file_);
      }
      std::string chunk;
      if (in.is_open()) {
        char buf[4096];
        while (in.read(buf, sizeof buf) || in.gcount() > 0) {
          chunk.append(buf, static_cast<std::size_t>(in.gcount()));
        }
        in.clear();  // at end of file: keep following
      }
      partial += chunk;
      std::size_t nl;
      while ((nl = partial.find('\n')) != std::string::npos) {
        const std::string line = partial.substr(0, nl);
        partial.erase(0, nl + 1);
        ProbeLine p;
        const std::lock_guard lock(mutex_);
        if (parse_probe_line(line, p)) {
          lines_.push_back(std::move(p));
        } else if (other_.size() < 100'000) {
          other_ += line + "\n";
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  std::filesystem::path file_;
  mutable std::mutex mutex_;
  std::vector<ProbeLine> lines_;
  std::string other_;  // the rest of the log (start-up lines), for saw()
  std::atomic<bool> stop_{false};
  std::thread reader_;
};

}  // namespace amr::tools
