#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "core/pipeline/option_table.h"
#include "tests/run_command.h"
#include "tools/cli/term_registry.h"

namespace wavefit {
namespace {

using testing::CountLines;
using testing::RunWavefit;

TEST(Cli, HelpListsCommands) {
  const auto result = RunWavefit("help");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("commands:"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("basis"), std::string::npos) << result.output;
}

TEST(Cli, NoCommandPrintsUsageAndFails) {
  const auto result = RunWavefit("");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("usage: wavefit"), std::string::npos) << result.output;
}

TEST(Cli, UnknownCommandIsOneLineError) {
  const auto result = RunWavefit("frobnicate");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_EQ(CountLines(result.output), 1) << result.output;
  EXPECT_NE(result.output.find("frobnicate"), std::string::npos) << result.output;
}

TEST(Cli, CommandHelpListsOnlyItsFlags) {
  const auto result = RunWavefit("basis --help");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("--degree"), std::string::npos) << result.output;
  EXPECT_EQ(result.output.find("--markerset"), std::string::npos) << result.output;
  EXPECT_EQ(RunWavefit("help basis").output, result.output);
}

// The residual terms' flags come from registrations compiled into the program: present in static
// and shared builds alike.
TEST(Cli, FitHelpListsTheResidualTermFlags) {
  const auto result = RunWavefit("fit --help");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  for (const char* flag : {"--joint_limits", "--limit_weight", "--limit_margin_deg", "--coarse_level"}) {
    EXPECT_NE(result.output.find(flag), std::string::npos) << flag << "\n" << result.output;
  }
}

// The fit's flags are the option table's, each with the table's help, and no other (but the
// residual terms' and --print_options_hash): one declaration per option.
TEST(Cli, FitFlagsAreTheOptionTable) {
  const auto result = RunWavefit("fit --help");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::set<std::string> listed;
  std::istringstream lines(result.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  --", 0) != 0 || line.find(" (") == std::string::npos) continue;
    listed.insert(line.substr(4, line.find(" (") - 4));
  }
  for (const core::OptionSpec& spec : core::FitOptionTable()) {
    EXPECT_TRUE(listed.count(spec.name)) << spec.name;
    EXPECT_NE(result.output.find(core::OptionHelp(spec)), std::string::npos) << spec.name;
    listed.erase(spec.name);
  }
  listed.erase("print_options_hash");
  for (const auto& term : tools::RegisteredTerms()) {
    for (const auto& flag : term.flags) listed.erase(flag.name);
  }
  for (const std::string& name : listed) ADD_FAILURE() << "fit flag --" << name << " is not in the option table";
}

TEST(Cli, FlagOfAnotherCommandIsRejected) {
  const auto result = RunWavefit("basis --markerset=x.csv");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_EQ(CountLines(result.output), 1) << result.output;
  EXPECT_NE(result.output.find("--markerset"), std::string::npos) << result.output;
}

TEST(Cli, UnknownFlagFails) {
  const auto result = RunWavefit("basis --no_such_flag=3");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("no_such_flag"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace wavefit
