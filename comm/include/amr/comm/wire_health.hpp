#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace amr::comm {

/// Samples one reader could not decode (malformed payloads: unknown encapsulation, truncated,
/// lengths past the end, ...). One per (DDS topic, reader participant) in the process; a
/// re-created reader of the same topic and participant continues the same count.
///
/// note_malformed() runs on a Fast DDS listener thread: it counts with an atomic and logs
/// rate-limited (the first kLoggedFirst, then at most one line per kLogPeriod with the count
/// so far), so a flood of bad samples cannot flood the log or stall the listener.
class ReaderHealth {
 public:
  static constexpr std::uint64_t kLoggedFirst = 3;
  static constexpr std::int64_t kLogPeriodNs = 5'000'000'000;  ///< [ns]

  ReaderHealth(std::string topic, std::string reader)
      : topic_(std::move(topic)), reader_(std::move(reader)) {}

  /// Counts one undecodable sample; logs "<topic> (reader <reader>): dropped an undecodable
  /// sample: <reason> (<n> so far)" when the rate limit allows. Returns the new count.
  std::uint64_t note_malformed(const std::string& reason) noexcept;

  std::uint64_t malformed() const noexcept { return malformed_.load(std::memory_order_relaxed); }
  const std::string& topic() const noexcept { return topic_; }
  const std::string& reader() const noexcept { return reader_; }

 private:
  std::string topic_;
  std::string reader_;
  std::atomic<std::uint64_t> malformed_{0};
  std::atomic<std::int64_t> next_log_ns_{0};  ///< steady clock
};

/// What GuardedType::deserialize() reports to the reader taking samples on this thread.
///
/// Why a side channel: deserialize() does not know its topic (one type serves every topic of
/// that type in a participant), and what Fast DDS does with a refusal depends on its version:
/// 2.9 removes the sample and goes on to the next one inside the same take, others hand the
/// half-filled sample out with `valid_data` set. deserialize() runs synchronously on the
/// thread that calls take, so the Reader (typed_pubsub.hpp) sets `health` before taking,
/// every refusal is counted there, and a sample is used only when the last deserialize() of
/// its take decoded it (`last_ok`).
struct DecodeContext {
  ReaderHealth* health = nullptr;  ///< the reader taking on this thread; null: nobody counts
  bool last_ok = true;             ///< the last deserialize() on this thread decoded its payload
  std::string last_reason;         ///< why it did not: the CDR library's message, or ours
};
/// This thread's context (thread_local).
DecodeContext& thread_decode_context() noexcept;

/// The counter of (topic, reader), created on first use. Start-up only (takes a mutex).
std::shared_ptr<ReaderHealth> reader_health(const std::string& dds_topic,
                                            const std::string& reader);

/// One row of the process's wire statistics.
struct ReaderHealthRow {
  std::string topic;   ///< DDS topic name ("rt/ticket")
  std::string reader;  ///< participant name of the reader ("amr_traffic_server", "amr_a")
  std::uint64_t malformed = 0;
};
/// Every reader created in this process so far, sorted by topic then reader.
std::vector<ReaderHealthRow> wire_health();
/// Status text: one line per reader, "<indent><topic>  reader=<reader>  malformed=<n>".
std::string format_wire_health(const std::vector<ReaderHealthRow>& rows,
                               const std::string& indent = "  ");
/// The readers that dropped something, "<topic> <n>" joined by ", " (topics read by several
/// participants of the process are summed); "" when none. RobotStatus::malformed.
std::string malformed_summary(const std::vector<ReaderHealthRow>& rows);
/// Sum of malformed samples over every reader of the process.
std::uint64_t total_malformed(const std::vector<ReaderHealthRow>& rows) noexcept;

}  // namespace amr::comm
