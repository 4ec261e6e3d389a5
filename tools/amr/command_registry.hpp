#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace amr::tools {

/// One `amr <name> ...` subcommand. `run` receives the arguments after the name and returns
/// the process exit status (0 success, 1 failure, 2 usage error).
struct Command {
  std::string_view name;
  std::string_view summary;  ///< one line for `amr help`
  std::string_view usage;    ///< full usage text for `amr help <name>`
  int (*run)(std::span<const std::string> args);
};

/// Every registered command, sorted by name.
const std::vector<Command>& commands();
const Command* find_command(std::string_view name);

struct Registrar {
  explicit Registrar(const Command& command);
};

}  // namespace amr::tools

/// Registers a subcommand from its own cmd_<name>.cpp:
///   AMR_REGISTER_COMMAND(jitter, "measure control-loop period jitter", kUsage, run_jitter);
#define AMR_REGISTER_COMMAND(ident, summary, usage, fn)                \
  static const ::amr::tools::Registrar amr_command_registrar_##ident { \
    ::amr::tools::Command {                                            \
#ident, summary, usage, fn                                       \
    }                                                                  \
  }

/// As above, for a command whose name is not an identifier ("fleet-load").
#define AMR_REGISTER_COMMAND_NAMED(ident, name, summary, usage, fn)    \
  static const ::amr::tools::Registrar amr_command_registrar_##ident { \
    ::amr::tools::Command {                                            \
      name, summary, usage, fn                                         \
    }                                                                  \
  }
