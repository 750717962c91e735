#include "tools/cli/command.h"

#include <cstdio>

namespace wavefit::tools {

namespace {
std::vector<Command>& Registry() {
  static std::vector<Command> registry;
  return registry;
}
}  // namespace

bool RegisterCommand(const Command& command) {
  Registry().push_back(command);
  return true;
}

const std::vector<Command>& RegisteredCommands() { return Registry(); }

int Fail(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "wavefit %s: error: %s\n", command.c_str(), message.c_str());
  return 1;
}

}  // namespace wavefit::tools
