#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "amr/core/result.hpp"
#include "amr/traffic/journal_storage.hpp"

namespace amr::traffic {

/// The last ticket the arbiter handled from one robot.
struct TicketCursor {
  std::uint64_t session = 0;
  std::uint64_t seq = 0;
  friend bool operator==(const TicketCursor&, const TicketCursor&) = default;
};

/// What survives a server restart: who holds which region and how far each robot's tickets
/// got (so a replayed old ticket is still recognised as stale). The waiting queue is not
/// journaled: waiting robots re-send their requests (RegionClient retries) after a restart.
struct ArbiterSnapshot {
  std::map<std::string, std::string> holders;   ///< region id -> robot id
  std::map<std::string, TicketCursor> cursors;  ///< robot id -> last ticket handled
  friend bool operator==(const ArbiterSnapshot&, const ArbiterSnapshot&) = default;
};

/// One state change. Records of one handled ticket are appended (and synced) together.
struct JournalRecord {
  enum class Kind : std::uint8_t { cursor, grant, free };
  Kind kind = Kind::cursor;
  std::string robot_id;   ///< cursor, grant
  std::string region_id;  ///< grant, free
  TicketCursor cursor;    ///< cursor
};

/// What open() found.
struct JournalReplay {
  ArbiterSnapshot snapshot;
  std::size_t records = 0;        ///< good records replayed
  std::size_t dropped_bytes = 0;  ///< corrupt or torn tail cut off (0 when clean)
  std::string problem;            ///< why the tail was dropped, empty when clean
};

/// Append-only journal of the region arbiter.
///
/// Each record is one text line `<crc32 hex> <kind> <fields...>\n` (fields percent-escaped),
/// so a torn write or a flipped bit shows up as a bad line. Replay stops at the first bad
/// line, reports it and truncates the file there: everything before it was synced before the
/// arbiter answered, so nothing the robots were told is lost. open() then compacts the log to
/// one snapshot; it compacts again every `compact_every` records.
class ArbiterJournal {
 public:
  explicit ArbiterJournal(JournalStorage& storage, std::size_t compact_every = 4096)
      : storage_(&storage), compact_every_(compact_every) {}

  core::Result<JournalReplay> open();
  /// Appends the records in one durable write and folds them into the snapshot.
  core::Status commit(const std::vector<JournalRecord>& records);
  const ArbiterSnapshot& snapshot() const noexcept { return snapshot_; }

  static std::string encode(const JournalRecord& record);
  /// Parses one line without its newline; false when it is malformed or its CRC is wrong.
  static bool decode(std::string_view line, JournalRecord& out);
  static void apply(const JournalRecord& record, ArbiterSnapshot& snapshot);

 private:
  core::Status compact();
  JournalStorage* storage_;
  std::size_t compact_every_;
  std::size_t since_compaction_ = 0;
  ArbiterSnapshot snapshot_;
};

}  // namespace amr::traffic
