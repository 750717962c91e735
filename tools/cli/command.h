#pragma once

#include <string>
#include <vector>

namespace wavefit::tools {

/// One git-style subcommand of the `wavefit` program (`wavefit basis`, `wavefit fit`, ...).
/// Flags defined with DEFINE_* in the command's own source file belong to it; flags it shares
/// with other commands (defined in tools/cli/flags.cc) are listed in `shared_flags`. Setting any
/// other flag is an error, so a typo or a flag meant for another command is never ignored.
struct Command {
  std::string name;
  std::string summary;  ///< One line for `wavefit help`.
  std::string usage;    ///< e.g. "--degree=M --level=J --matrix=P|Q|G".
  std::string file;     ///< __FILE__ of the command's source (owns the flags defined there).
  std::vector<std::string> shared_flags;
  /// Runs after flags are parsed; `args` are the positional arguments. Returns the exit status.
  int (*run)(const std::vector<std::string>& args) = nullptr;
  /// Optional: runs before flags are parsed, e.g. to register flags of residual plug-ins.
  void (*prepare)() = nullptr;
  /// Optional: another command whose flags this one accepts too, for a command that runs it
  /// and passes them on (`wavefit batch` runs `wavefit fit` per clip).
  std::string accepts_flags_of = "";
};

/// Adds a command to the registry; returns true so it can initialise a static.
bool RegisterCommand(const Command& command);
const std::vector<Command>& RegisteredCommands();

/// Prints "wavefit COMMAND: error: MESSAGE" as one line on stderr and returns 1, the exit status
/// of every failed command: `return Fail("basis", error);`.
int Fail(const std::string& command, const std::string& message);

}  // namespace wavefit::tools

#define WAVEFIT_REGISTER_COMMAND(id, ...) \
  static const bool wavefit_command_registered_##id = ::wavefit::tools::RegisterCommand(__VA_ARGS__)
