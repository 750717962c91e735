#include "tools/cli/batch/summary.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

namespace wavefit::tools::batch {
namespace {

std::string WriteReport(const std::string& name, const nlohmann::json& report) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << report.dump(1);
  return path;
}

nlohmann::json Report() {
  return {{"method", "wavelet"},
          {"frames", 601},
          {"duration_s", 5.0},
          {"marker_rms_m", 0.00175},
          {"per_marker_rms_m", {{"LANK", 0.001}, {"RFIN", 0.0042}, {"C7", nullptr}}},
          {"limits", {{"position_violations", 3}, {"velocity_violations", 2}}},
          {"rounds", nlohmann::json::array({1, 2, 3})},
          {"total_seconds", 7.25},
          {"options_hash", "0123456789abcdef"}};
}

TEST(ReadClipReport, TakesTheSummaryFieldsFromAFitReport) {
  ClipSummary clip;
  std::string hash, error;
  ASSERT_TRUE(ReadClipReport(WriteReport("summary_report.json", Report()), &clip, &hash, &error)) << error;
  EXPECT_TRUE(clip.ok);
  EXPECT_EQ(clip.method, "wavelet");
  EXPECT_EQ(clip.frames, 601);
  EXPECT_DOUBLE_EQ(clip.duration_s, 5.0);
  EXPECT_DOUBLE_EQ(clip.marker_rms_mm, 1.75);
  EXPECT_EQ(clip.worst_marker, "RFIN");
  EXPECT_DOUBLE_EQ(clip.worst_marker_rms_mm, 4.2);
  EXPECT_EQ(clip.limit_violations, 5);
  EXPECT_EQ(clip.rounds, 3);
  EXPECT_DOUBLE_EQ(clip.seconds, 7.25);
  EXPECT_EQ(hash, "0123456789abcdef");
}

TEST(ReadClipReport, MissingOrBrokenReportsAreErrorsNamingTheFile) {
  ClipSummary clip;
  std::string error;
  const std::string absent = ::testing::TempDir() + "absent_report.json";
  EXPECT_FALSE(ReadClipReport(absent, &clip, nullptr, &error));
  EXPECT_EQ(error, absent + ": no report (the fit did not finish)");
  const std::string broken = ::testing::TempDir() + "broken_report.json";
  std::ofstream(broken) << "{\"frames\": 3,";
  EXPECT_FALSE(ReadClipReport(broken, &clip, nullptr, &error));
  EXPECT_EQ(error.rfind(broken + ": not valid JSON", 0), 0u) << error;
  nlohmann::json report = Report();
  report.erase("frames");
  const std::string partial = WriteReport("partial_report.json", report);
  EXPECT_FALSE(ReadClipReport(partial, &clip, nullptr, &error));
  EXPECT_EQ(error.rfind(partial + ": not a wavefit fit report", 0), 0u) << error;
}

std::vector<ClipSummary> Clips() {
  ClipSummary ok;
  ok.row = 1;
  ok.clip = "walk";
  ok.ok = true;
  ok.frames = 601;
  ok.duration_s = 5;
  ok.method = "wavelet";
  ok.marker_rms_mm = 1.75;
  ok.worst_marker = "RFIN";
  ok.worst_marker_rms_mm = 4.2;
  ok.limit_violations = 5;
  ok.rounds = 3;
  ok.seconds = 7.25;
  ClipSummary failed;
  failed.row = 2;
  failed.clip = "bad";
  failed.error = "bad.trc:1: not a TRC file, nor | anything\nelse";
  return {ok, failed};
}

TEST(SummaryCsv, RoundTripsThroughParseSummaryCsvErrorsWithCommasIncluded) {
  const std::string text = SummaryCsv(Clips());
  EXPECT_EQ(text,
            SummaryCsvHeader() + "\n" +
                "1,walk,601,5.000,wavelet,1.750,RFIN,4.200,5,3,7.25,ok,\n"
                "2,bad,,,,,,,,,,failed,bad.trc:1: not a TRC file, nor | anything else\n");
  std::vector<ClipSummary> parsed;
  std::string error;
  ASSERT_TRUE(ParseSummaryCsv(text, "s.csv", &parsed, &error)) << error;
  EXPECT_EQ(SummaryCsv(parsed), text);
  EXPECT_EQ(parsed[1].error, "bad.trc:1: not a TRC file, nor | anything else");

  EXPECT_FALSE(ParseSummaryCsv("clip,frames\n", "s.csv", &parsed, &error));
  EXPECT_EQ(error.rfind("s.csv:1: not a wavefit batch summary", 0), 0u) << error;
  EXPECT_FALSE(ParseSummaryCsv(SummaryCsvHeader() + "\n1,walk,x,5,wavelet,1,RFIN,4,5,3,7,ok,\n", "s.csv", &parsed, &error));
  EXPECT_EQ(error, "s.csv:2: bad number in clip 'walk'");
  EXPECT_FALSE(ParseSummaryCsv(SummaryCsvHeader() + "\n1,walk,ok\n", "s.csv", &parsed, &error));
  EXPECT_EQ(error, "s.csv:2: 3 fields, expected 13");
  EXPECT_FALSE(ParseSummaryCsv(SummaryCsvHeader() + "\n1,walk,,,,,,,,,,maybe,\n", "s.csv", &parsed, &error));
  EXPECT_EQ(error, "s.csv:2: status must be ok or failed, got 'maybe'");
}

TEST(SummaryMarkdown, IsATableWithTotalsAndEscapedBars) {
  const std::string text = SummaryMarkdown(Clips());
  EXPECT_NE(text.find("| 1 | walk | 601 | 5.000 | wavelet | 1.750 | RFIN | 4.200 | 5 | 3 | 7.25 | ok |  |\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("nor \\| anything else |"), std::string::npos) << text;
  EXPECT_NE(text.find("2 clips: 1 ok, 1 failed; 601 frames, 5.0 s of capture fitted."), std::string::npos) << text;
  EXPECT_EQ(TotalsLine({Clips()[0]}), "1 clip: 1 ok, 0 failed");
}

TEST(ShardSummaryName, RoundTripsAndRejectsOtherNames) {
  int shard = 0, num_shards = 0;
  EXPECT_EQ(ShardSummaryName(3, 64), "shard-3-of-64.csv");
  EXPECT_TRUE(ParseShardSummaryName("shard-3-of-64.csv", &shard, &num_shards));
  EXPECT_EQ(shard, 3);
  EXPECT_EQ(num_shards, 64);
  for (const char* name : {"shard-3-of-64.csv.tmp", "shard-03-of-64.csv", "summary.csv", "shard-3-of-64.md"}) {
    EXPECT_FALSE(ParseShardSummaryName(name, &shard, &num_shards)) << name;
  }
}

}  // namespace
}  // namespace wavefit::tools::batch
