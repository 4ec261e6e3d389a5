#include "command_registry.hpp"

#include <algorithm>

namespace amr::tools {

namespace {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

}  // namespace

Registrar::Registrar(const Command& command) {
  auto& all = registry();
  all.push_back(command);
  std::sort(all.begin(), all.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
}

const std::vector<Command>& commands() {
  return registry();
}

const Command* find_command(std::string_view name) {
  for (const auto& c : registry()) {
    if (c.name == name) {
      return &c;
    }
  }
  return nullptr;
}

}  // namespace amr::tools
