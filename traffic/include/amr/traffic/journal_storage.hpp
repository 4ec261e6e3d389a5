#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "amr/core/result.hpp"

namespace amr::traffic {

/// Where the arbiter's journal lives: an append-only byte log that can be read back whole,
/// cut at a length (to drop a corrupt tail) and atomically replaced (compaction).
class JournalStorage {
 public:
  virtual ~JournalStorage() = default;
  virtual core::Result<std::string> read_all() = 0;
  /// Appends `bytes`; the data is durable when this returns ok.
  virtual core::Status append(std::string_view bytes) = 0;
  /// Cuts the log to its first `size` bytes (durably).
  virtual core::Status truncate(std::size_t size) = 0;
  /// Replaces the whole log with `bytes`, atomically: after a crash either the old or the new
  /// content is there, never a mixture.
  virtual core::Status replace(std::string_view bytes) = 0;
};

/// A journal file: O_APPEND writes each followed by fdatasync; replace() writes a sibling
/// temporary file, fsyncs it, renames it over the journal and fsyncs the directory.
class FileJournalStorage final : public JournalStorage {
 public:
  explicit FileJournalStorage(std::filesystem::path path);
  ~FileJournalStorage() override;
  FileJournalStorage(const FileJournalStorage&) = delete;
  FileJournalStorage& operator=(const FileJournalStorage&) = delete;

  core::Result<std::string> read_all() override;
  core::Status append(std::string_view bytes) override;
  core::Status truncate(std::size_t size) override;
  core::Status replace(std::string_view bytes) override;
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  core::Status ensure_open();
  std::filesystem::path path_;
  int fd_ = -1;
};

/// In-memory storage for tests and the lockstep simulator; `contents()` survives an arbiter
/// "crash" (destroying the arbiter) so a restart can be replayed from it.
class MemoryJournalStorage final : public JournalStorage {
 public:
  core::Result<std::string> read_all() override { return contents_; }
  core::Status append(std::string_view bytes) override;
  core::Status truncate(std::size_t size) override;
  core::Status replace(std::string_view bytes) override;

  std::string& contents() noexcept { return contents_; }
  /// While set, append() fails (to test that a storage failure changes nothing).
  void set_fail_appends(bool fail) noexcept { fail_appends_ = fail; }

 private:
  std::string contents_;
  bool fail_appends_ = false;
};

}  // namespace amr::traffic
