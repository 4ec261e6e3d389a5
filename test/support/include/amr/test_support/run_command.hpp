#pragma once

#include <string>

namespace amr::test_support {

/// Runs `command` through the shell and returns its standard output; `status` is pclose's
/// (use WIFEXITED / WEXITSTATUS), -1 when the command could not be started.
std::string run_command(const std::string& command, int& status);

}  // namespace amr::test_support
