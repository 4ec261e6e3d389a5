#include "amr/test_support/run_command.hpp"

#include <array>
#include <cstdio>

namespace amr::test_support {

std::string run_command(const std::string& command, int& status) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    status = -1;
    return out;
  }
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) {
    out += buffer.data();
  }
  status = pclose(pipe);
  return out;
}

}  // namespace amr::test_support
