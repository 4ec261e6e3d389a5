#include "proc_usage.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

namespace amr::tools::fleet_load {

std::optional<ProcUsage> read_proc_usage(pid_t pid) {
  const std::string base = "/proc/" + std::to_string(pid);
  std::ifstream stat(base + "/stat");
  std::string line;
  if (!std::getline(stat, line)) {
    return std::nullopt;
  }
  // The command name (field 2) is in parentheses and may hold spaces: fields count from the
  // last ')'. utime and stime are fields 14 and 15.
  const auto close = line.rfind(')');
  if (close == std::string::npos) {
    return std::nullopt;
  }
  std::istringstream fields(line.substr(close + 2));
  std::string f;
  unsigned long long utime = 0;
  unsigned long long stime = 0;
  for (int k = 3; k <= 15 && fields >> f; ++k) {
    if (k == 14) {
      utime = std::stoull(f);
    } else if (k == 15) {
      stime = std::stoull(f);
    }
  }
  if (!fields) {
    return std::nullopt;
  }
  ProcUsage u;
  u.cpu_s = static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
  std::ifstream status(base + "/status");
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) {
      u.rss_mb = std::stod(line.substr(6)) / 1024.0;  // kB
    }
  }
  return u;
}

std::optional<double> mem_available_mb() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MemAvailable:", 0) == 0) {
      return std::stod(line.substr(13)) / 1024.0;  // kB
    }
  }
  return std::nullopt;
}

double own_rss_mb() {
  const auto u = read_proc_usage(::getpid());
  return u ? u->rss_mb : 0.0;
}

}  // namespace amr::tools::fleet_load
