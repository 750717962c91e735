// wavefit: git-style command-line front end. `wavefit help` lists the subcommands,
// `wavefit SUBCOMMAND --help` (or `wavefit help SUBCOMMAND`) lists that subcommand's flags.

#include <gflags/gflags.h>
#include <glog/logging.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "tools/cli/command.h"

namespace wavefit::tools {
namespace {

const Command* FindCommand(const std::string& name) {
  for (const Command& command : RegisteredCommands()) {
    if (command.name == name) return &command;
  }
  return nullptr;
}

bool DefinesOrSharesFlag(const Command& command, const gflags::CommandLineFlagInfo& flag) {
  if (flag.filename == command.file) return true;
  return std::find(command.shared_flags.begin(), command.shared_flags.end(), flag.name) !=
         command.shared_flags.end();
}

bool OwnsFlag(const Command& command, const gflags::CommandLineFlagInfo& flag) {
  if (DefinesOrSharesFlag(command, flag)) return true;
  const Command* other = command.accepts_flags_of.empty() ? nullptr : FindCommand(command.accepts_flags_of);
  return other != nullptr && DefinesOrSharesFlag(*other, flag);
}

// Flags defined by wavefit's own tools (as opposed to gflags' and glog's).
bool IsWavefitFlag(const gflags::CommandLineFlagInfo& flag) {
  return flag.filename.find("tools/") != std::string::npos;
}

void PrintCommandList() {
  std::vector<Command> commands = RegisteredCommands();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  std::printf("usage: wavefit COMMAND [--flags] [--flagfile=FILE]\n\ncommands:\n");
  for (const Command& command : commands) {
    std::printf("  %-12s %s\n", command.name.c_str(), command.summary.c_str());
  }
  std::printf("  %-12s %s\n", "help", "List the commands, or a command's flags: wavefit help COMMAND");
  std::printf(
      "\nRun `wavefit COMMAND --help` for a command's flags. Units: metres, radians, seconds.\n");
}

void PrintCommandHelp(const Command& command) {
  std::printf("usage: wavefit %s %s\n\n%s\n\nflags:\n", command.name.c_str(),
              command.usage.c_str(), command.summary.c_str());
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  std::sort(flags.begin(), flags.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& flag : flags) {
    if (!IsWavefitFlag(flag) || !DefinesOrSharesFlag(command, flag)) continue;
    std::string value = flag.type == "string" ? "\"" + flag.default_value + "\"" : flag.default_value;
    std::printf("  --%s (%s, default %s)\n      %s\n", flag.name.c_str(), flag.type.c_str(),
                value.c_str(), flag.description.c_str());
  }
  std::printf("  --flagfile=FILE\n      Read flags from FILE, one --name=value a line (see configs/).\n");
  if (!command.accepts_flags_of.empty()) {
    std::printf("  and every flag of `wavefit %s` (see `wavefit %s --help`), passed on to it.\n",
                command.accepts_flags_of.c_str(), command.accepts_flags_of.c_str());
  }
}

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  for (const Command& command : RegisteredCommands()) {
    if (command.prepare != nullptr) command.prepare();
  }
  if (argc < 2 || std::strcmp(argv[1], "help") == 0 || std::strcmp(argv[1], "--help") == 0 ||
      std::strcmp(argv[1], "-h") == 0) {
    if (argc >= 3 && std::strcmp(argv[1], "help") == 0) {
      const Command* command = FindCommand(argv[2]);
      if (command == nullptr) {
        std::fprintf(stderr, "wavefit: error: unknown command '%s' (see `wavefit help`)\n", argv[2]);
        return 2;
      }
      PrintCommandHelp(*command);
      return 0;
    }
    PrintCommandList();
    return argc < 2 ? 2 : 0;
  }
  const Command* command = FindCommand(argv[1]);
  if (command == nullptr) {
    std::fprintf(stderr, "wavefit: error: unknown command '%s' (see `wavefit help`)\n", argv[1]);
    return 2;
  }

  // gflags sees "wavefit COMMAND" as the program name and the rest as flags.
  std::string program = std::string("wavefit ") + command->name;
  std::vector<char*> args;
  args.push_back(program.data());
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  int flag_argc = static_cast<int>(args.size());
  char** flag_argv = args.data();
  gflags::SetUsageMessage("wavefit " + command->name + " " + command->usage);
  gflags::SetVersionString("0.1.0");
  gflags::ParseCommandLineNonHelpFlags(&flag_argc, &flag_argv, /*remove_flags=*/true);
  std::string help;
  if (gflags::GetCommandLineOption("help", &help) && help == "true") {
    PrintCommandHelp(*command);
    return 0;
  }
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  for (const auto& flag : flags) {
    if (!flag.is_default && IsWavefitFlag(flag) && !OwnsFlag(*command, flag)) {
      std::fprintf(stderr, "wavefit %s: error: flag --%s is not used by this command (see `wavefit %s --help`)\n",
                   command->name.c_str(), flag.name.c_str(), command->name.c_str());
      return 2;
    }
  }
  google::InitGoogleLogging("wavefit");
  std::vector<std::string> positional(flag_argv + 1, flag_argv + flag_argc);
  return command->run(positional);
}

}  // namespace
}  // namespace wavefit::tools

int main(int argc, char** argv) { return wavefit::tools::Main(argc, argv); }
