// amr: the tool belt. `amr help` lists the subcommands.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "args.hpp"
#include "command_registry.hpp"

namespace {

void print_overview() {
  std::cout << "usage: amr <command> [options]\n\ncommands:\n";
  for (const auto& c : amr::tools::commands()) {
    std::cout << "  " << c.name << std::string(c.name.size() < 12 ? 12 - c.name.size() : 1, ' ')
              << c.summary << "\n";
  }
  std::cout << "\n`amr help <command>` shows a command's options.\n";
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    if (args.size() >= 2) {
      if (const auto* c = amr::tools::find_command(args[1])) {
        std::cout << c->usage;
        return 0;
      }
      std::cerr << "amr: unknown command '" << args[1] << "'\n";
      return 2;
    }
    print_overview();
    return args.empty() ? 2 : 0;
  }
  const auto* command = amr::tools::find_command(args[0]);
  if (command == nullptr) {
    std::cerr << "amr: unknown command '" << args[0] << "' (see `amr help`)\n";
    return 2;
  }
  try {
    return command->run(std::span<const std::string>(args).subspan(1));
  } catch (const amr::tools::UsageError& e) {
    std::cerr << "amr " << command->name << ": " << e.what() << "\n\n" << command->usage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "amr " << command->name << ": " << e.what() << "\n";
    return 1;
  }
}
