#include <iostream>

#include "command_registry.hpp"

namespace {

int run_version(std::span<const std::string> /*args*/) {
  std::cout << "amr 0.1.0\n";
  return 0;
}

}  // namespace

AMR_REGISTER_COMMAND(version, "print the version", "usage: amr version\n", run_version);
