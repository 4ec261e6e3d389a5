#include "amr/test_support/temp_dir.hpp"

#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace amr::test_support {

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "amr-test-XXXXXX").string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (mkdtemp(buffer.data()) == nullptr) {
    throw std::runtime_error("mkdtemp failed for " + pattern);
  }
  path_ = buffer.data();
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

std::filesystem::path TempDir::write(std::string_view name, std::string_view content) const {
  const auto file = path_ / name;
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out << content;
  return file;
}

std::filesystem::path source_dir() {
  const char* dir = std::getenv("AMR_SOURCE_DIR");
  if (dir == nullptr) {
    throw std::runtime_error("AMR_SOURCE_DIR is not set (run the test through ctest)");
  }
  return dir;
}

}  // namespace amr::test_support
