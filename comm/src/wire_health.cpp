#include "amr/comm/wire_health.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <utility>

namespace amr::comm {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::pair<std::string, std::string>, std::shared_ptr<ReaderHealth>> readers;
};

Registry& registry() {
  static Registry r;  // lives to process exit: listener threads may count until then
  return r;
}

std::int64_t steady_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

DecodeContext& thread_decode_context() noexcept {
  thread_local DecodeContext context;
  return context;
}

std::uint64_t ReaderHealth::note_malformed(const std::string& reason) noexcept {
  const std::uint64_t n = malformed_.fetch_add(1, std::memory_order_relaxed) + 1;
  bool log = n <= kLoggedFirst;
  if (!log) {
    const std::int64_t now = steady_ns();
    std::int64_t due = next_log_ns_.load(std::memory_order_relaxed);
    log = now >= due &&
          next_log_ns_.compare_exchange_strong(due, now + kLogPeriodNs, std::memory_order_relaxed);
  } else {
    next_log_ns_.store(steady_ns() + kLogPeriodNs, std::memory_order_relaxed);
  }
  if (log) {
    // One fprintf: a whole line even when several listener threads log at once.
    std::fprintf(
        stderr, "amr comm: %s (reader %s): dropped an undecodable sample: %s (%llu so far)\n",
        topic_.c_str(), reader_.c_str(), reason.c_str(), static_cast<unsigned long long>(n));
  }
  return n;
}

std::shared_ptr<ReaderHealth> reader_health(const std::string& dds_topic,
                                            const std::string& reader) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  auto& slot = r.readers[{dds_topic, reader}];
  if (!slot) {
    slot = std::make_shared<ReaderHealth>(dds_topic, reader);
  }
  return slot;
}

std::vector<ReaderHealthRow> wire_health() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<ReaderHealthRow> rows;
  rows.reserve(r.readers.size());
  for (const auto& [key, h] : r.readers) {
    rows.push_back({key.first, key.second, h->malformed()});
  }
  return rows;  // std::map order: by topic, then reader
}

std::string format_wire_health(const std::vector<ReaderHealthRow>& rows,
                               const std::string& indent) {
  std::string out;
  for (const auto& row : rows) {
    out += indent + row.topic + "  reader=" + row.reader +
           "  malformed=" + std::to_string(row.malformed) + "\n";
  }
  return out;
}

std::string malformed_summary(const std::vector<ReaderHealthRow>& rows) {
  std::map<std::string, std::uint64_t> per_topic;
  for (const auto& row : rows) {
    if (row.malformed > 0) {
      per_topic[row.topic] += row.malformed;
    }
  }
  std::string out;
  for (const auto& [topic, n] : per_topic) {
    out += (out.empty() ? "" : ", ") + topic + " " + std::to_string(n);
  }
  return out;
}

std::uint64_t total_malformed(const std::vector<ReaderHealthRow>& rows) noexcept {
  std::uint64_t n = 0;
  for (const auto& row : rows) {
    n += row.malformed;
  }
  return n;
}

}  // namespace amr::comm
