#include "suite/default_files.hpp"

#include <system_error>
#include <vector>

namespace amr::tools {

std::optional<std::filesystem::path> shipped_config_file(const std::filesystem::path& relative) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::vector<std::filesystem::path> roots;
  if (!ec) {
    roots.push_back(exe.parent_path().parent_path().parent_path() / "config");  // build/bin/amr
    roots.push_back(exe.parent_path().parent_path() / "share" / "amr");         // prefix/bin/amr
  }
  roots.push_back(std::filesystem::current_path(ec) / "config");
  for (const auto& root : roots) {
    const auto candidate = root / relative;
    if (std::filesystem::exists(candidate, ec)) {
      return candidate.lexically_normal();
    }
  }
  return std::nullopt;
}

}  // namespace amr::tools
