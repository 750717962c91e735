// `wavefit basis`: CSV output of P, Q, G and samples, and one-line errors for bad flags.

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "tests/run_command.h"

namespace wavefit {
namespace {

using testing::CountLines;
using testing::RunWavefit;

std::vector<std::vector<double>> ParseCsv(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

TEST(BasisCommand, HelpListsItsFlagsAndSaysGIsOfLevelJ) {
  const auto result = RunWavefit("basis --help");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  for (const char* flag : {"--degree", "--level", "--matrix", "--samples", "--derivative"}) {
    EXPECT_NE(result.output.find(flag), std::string::npos) << flag << "\n" << result.output;
  }
  EXPECT_NE(result.output.find("Gram matrix of level J"), std::string::npos) << result.output;
}

TEST(BasisCommand, PrintsMatricesOfTheDocumentedShape) {
  const auto p = RunWavefit("basis --degree=3 --level=2 --matrix=P");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  const auto p_rows = ParseCsv(p.output);
  ASSERT_EQ(p_rows.size(), 11u);  // NumBSplines(3, 3)
  for (const auto& row : p_rows) {
    ASSERT_EQ(row.size(), 7u);  // NumBSplines(3, 2)
    double sum = 0.0;
    for (double v : row) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-15);
  }
  const auto q = ParseCsv(RunWavefit("basis --degree=3 --level=2 --matrix=Q").output);
  ASSERT_EQ(q.size(), 11u);
  EXPECT_EQ(q[0].size(), 4u);
  const auto g = ParseCsv(RunWavefit("basis --degree=3 --level=2 --matrix=G").output);
  ASSERT_EQ(g.size(), 7u);
  EXPECT_EQ(g[0].size(), 7u);
  EXPECT_EQ(
      ParseCsv(RunWavefit("basis --degree=5 --level=3 --matrix=G --derivative=5").output).size(),
      13u);
}

TEST(BasisCommand, LevelZeroCubicWaveletIsOneMinusTwoThreeMinusTwoOne) {
  const auto result = RunWavefit("basis --degree=3 --level=0 --matrix=Q");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto q = ParseCsv(result.output);
  ASSERT_EQ(q.size(), 5u);
  const double expected[] = {1, -2, 3, -2, 1};
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(q[k][0] / q[0][0], expected[k], 1e-12);
  EXPECT_GT(q[0][0], 0.0);
}

TEST(BasisCommand, SamplesPrintHeaderAndEveryFunction) {
  const auto result = RunWavefit("basis --degree=3 --level=2 --samples=9");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::istringstream lines(result.output);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("t,phi_0,", 0), 0u) << header;
  EXPECT_NE(header.find(",phi_6,psi_0,"), std::string::npos) << header;
  EXPECT_NE(header.find(",psi_3"), std::string::npos) << header;
  std::string rest((std::istreambuf_iterator<char>(lines)), std::istreambuf_iterator<char>());
  const auto rows = ParseCsv(rest);
  ASSERT_EQ(rows.size(), 9u);
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 1u + 7u + 4u);
    double sum = 0.0;
    for (int i = 1; i <= 7; ++i) sum += row[i];
    EXPECT_NEAR(sum, 1.0, 1e-14);  // Partition of unity of the B-splines.
  }
  EXPECT_EQ(rows.front()[0], 0.0);
  EXPECT_EQ(rows.back()[0], 1.0);
  EXPECT_EQ(rows.back()[7], 1.0);  // The last B-spline interpolates the end.
}

TEST(BasisCommand, OutOfRangeFlagsAreOneLineErrorsNamingTheFlag) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--degree=0 --level=2 --matrix=P", "--degree"},
      {"--degree=6 --level=2 --matrix=P", "--degree"},
      {"--degree=3 --level=-1 --matrix=P", "--level"},
      {"--degree=3 --level=11 --matrix=Q", "--level"},
      {"--degree=3 --level=14 --samples=10", "--level"},
      {"--degree=3 --level=2 --matrix=R", "--matrix"},
      {"--degree=3 --level=2 --samples=1", "--samples"},
      {"--degree=3 --level=2 --matrix=G --derivative=4", "--derivative"},
      {"--degree=3 --level=2 --matrix=G --derivative=-1", "--derivative"},
      {"--degree=3 --level=2", "--matrix"},
  };
  for (const auto& [flags, named] : cases) {
    const auto result = RunWavefit("basis " + flags);
    EXPECT_NE(result.exit_code, 0) << flags;
    EXPECT_EQ(CountLines(result.output), 1) << flags << "\n" << result.output;
    EXPECT_NE(result.output.find(named), std::string::npos) << flags << "\n" << result.output;
  }
}

}  // namespace
}  // namespace wavefit
