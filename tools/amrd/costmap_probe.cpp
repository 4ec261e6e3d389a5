#include "costmap_probe.hpp"

#include <cstdio>
#include <ctime>
#include <string>

#include "daemon_log.hpp"

namespace amr::tools {

CostmapProbe::CostmapProbe(costmap::LayeredCostmap& costmap, const costmap::InputSignal& published,
                           std::vector<core::Vec2> points)
    : costmap_(costmap), published_(published), points_(std::move(points)) {}

void CostmapProbe::start() {
  if (running_.exchange(true)) {
    return;
  }
  thread_ = std::thread([this] { run(); });
}

void CostmapProbe::stop() {
  running_.store(false, std::memory_order_release);
  if (thread_.joinable()) {
    thread_.join();  // the thread looks at running_ at least every 100 ms
  }
}

void CostmapProbe::run() {
  std::vector<int> last(points_.size(), -2);
  std::vector<int> costs(points_.size());
  std::uint64_t seen = 0;
  while (running_.load(std::memory_order_acquire)) {
    const std::uint32_t count = published_.count();
    if (costmap_.snapshots().latest_version() != seen) {
      const auto snapshot = costmap_.acquire();
      timespec ts{};
      ::clock_gettime(CLOCK_REALTIME, &ts);
      const long long wall = static_cast<long long>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
      seen = snapshot->version();
      for (std::size_t i = 0; i < points_.size(); ++i) {
        const auto c = snapshot->costs().value_at(points_[i]);
        costs[i] = c ? static_cast<int>(*c) : -1;
      }
      if (costs != last) {
        last = costs;
        std::string line;
        for (const int c : costs) {
          char word[8];
          std::snprintf(word, sizeof word, " %d", c);
          line.append(word);
        }
        daemon_log("costmap probe: snapshot %llu at %lld ns:%s",
                   static_cast<unsigned long long>(seen), wall, line.c_str());
      }
    }
    published_.wait(count, core::from_seconds(0.1));
  }
}

}  // namespace amr::tools
