#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace amr::test_support {

/// A fresh directory under $TMPDIR, removed with everything in it when this goes out of scope.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const noexcept { return path_; }
  /// Writes `content` to path()/name and returns the full path.
  std::filesystem::path write(std::string_view name, std::string_view content) const;

 private:
  std::filesystem::path path_;
};

/// The repository root (AMR_SOURCE_DIR, set by ctest), for tests that read shipped files.
std::filesystem::path source_dir();

}  // namespace amr::test_support
