#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace wavefit {
namespace {

using testing::CountLines;
using testing::FileExists;
using testing::RunWavefit;
using testing::SourcePath;

const std::string kModel = "--model=" + SourcePath("configs/models/performer.urdf");
const std::string kSet = SourcePath("configs/markersets/performer_cmu41.csv");

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// The CMU set's marker and link columns only.
std::string LinksMap() {
  std::ifstream in(kSet);
  std::ostringstream out;
  out << "marker,link\n";
  bool header = true;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::istringstream fields(line);
    std::string marker, link;
    std::getline(fields, marker, ',');
    std::getline(fields, link, ',');
    out << marker << "," << link << "\n";
  }
  return WriteFile("markerset_links.csv", out.str());
}

std::string SyntheticClip() {
  static const std::string dir = ::testing::TempDir() + "markerset_command_synth";
  static bool made = false;
  if (!made) {
    const auto result = RunWavefit("synth " + kModel + " --markerset=" + kSet +
                                   " --duration=4 --synth_rate=30 --noise_mm=0.5 --seed=12 --out=" + dir);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    made = true;
  }
  return dir + "/markers.trc";
}

// A 2 s standing trial in the performer's neutral pose (every joint at 0), 0.5 mm noise.
std::string NeutralClip() {
  static const std::string dir = ::testing::TempDir() + "markerset_command_neutral";
  static bool made = false;
  if (!made) {
    SyntheticClip();
    std::ifstream truth(::testing::TempDir() + "markerset_command_synth/truth.csv");
    std::string header;
    std::getline(truth, header);
    std::ostringstream text;
    text << header << "\n";
    const int columns = static_cast<int>(std::count(header.begin(), header.end(), ','));
    for (int k = 0; k <= 60; ++k) {
      char time[32];
      std::snprintf(time, sizeof(time), "%.17g", k / 30.0);
      text << time;
      // base_rx, base_ry, base_rz, base_x, base_y, base_z, then the joints.
      for (int c = 1; c <= columns; ++c) text << "," << (c == 3 ? "0.4" : c == 6 ? "0.93" : "0");
      text << "\n";
    }
    const std::string truth_path = WriteFile("neutral_truth.csv", text.str());
    const auto result = RunWavefit("synth " + kModel + " --markerset=" + kSet + " --truth=" + truth_path +
                                   " --noise_mm=0.5 --seed=13 --out=" + dir);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    made = true;
  }
  return dir + "/markers.trc";
}

TEST(MarkersetCommand, ANeutralTrialIsSolvedWithTheMovingOneInMarkersetAndFit) {
  const std::string out = ::testing::TempDir() + "placed_neutral_set.csv";
  auto result = RunWavefit("markerset --markers=" + SyntheticClip() + " " + kModel + " --links=" + LinksMap() +
                           " --neutral=" + NeutralClip() + " --out=" + out);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream set(out);
  std::string first_line;
  std::getline(set, first_line);
  EXPECT_NE(first_line.find("with the neutral pose of " + NeutralClip()), std::string::npos) << first_line;
  // fit --calibrate: a links-only set placed on the last trial, the first as the neutral pose.
  result = RunWavefit("fit --calibrate --calibration_frames=40 --method=sequential --markers=" + SyntheticClip() + " " +
                      kModel + " --markerset=" + LinksMap() + " --calibration_markers=" + NeutralClip() + "," +
                      SyntheticClip() + " --out=" + ::testing::TempDir() + "neutral_fit");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("41 marker offsets placed from " + SyntheticClip() + " with the neutral pose of " +
                               NeutralClip()),
            std::string::npos)
      << result.output;
  // A moving first trial is no neutral pose: fit places without one and says so.
  result = RunWavefit("fit --calibrate --calibration_frames=30 --method=sequential --markers=" + SyntheticClip() + " " +
                      kModel + " --markerset=" + LinksMap() + " --calibration_markers=" + SyntheticClip() + "," +
                      SyntheticClip() + " --out=" + ::testing::TempDir() + "two_moving_fit");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("warning: " + SyntheticClip() + ": the neutral trial moves (joint range "),
            std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("41 marker offsets placed from " + SyntheticClip() + " ("), std::string::npos)
      << result.output;
  // A moving trial given as the neutral one is refused, naming it.
  result = RunWavefit("markerset --markers=" + SyntheticClip() + " " + kModel + " --links=" + LinksMap() +
                      " --neutral=" + SyntheticClip() + " --placement_rounds=1 --placement_frames=30 --out=" + out +
                      ".never");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(CountLines(result.output), 1) << result.output;
  EXPECT_NE(result.output.find(SyntheticClip() + ": the neutral trial moves"), std::string::npos) << result.output;
  EXPECT_FALSE(FileExists(out + ".never"));
}

TEST(MarkersetCommand, WritesASetAndReportThatFitLoads) {
  const std::string out = ::testing::TempDir() + "placed_set.csv";
  const auto result =
      RunWavefit("markerset --markers=" + SyntheticClip() + " " + kModel + " --links=" + LinksMap() + " --out=" + out);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("markerset: 41 of 41 offsets estimated"), std::string::npos) << result.output;
  ASSERT_TRUE(FileExists(::testing::TempDir() + "placed_set_report.json"));
  std::ifstream report_file(::testing::TempDir() + "placed_set_report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_LT(report["marker_rms_mm"].get<double>(), 1.5);
  ASSERT_EQ(report["markers"].size(), 41u);
  for (const auto& m : report["markers"]) {
    EXPECT_TRUE(m.contains("offset_m") && m.contains("distance_from_bone_mm") && m.contains("rms_mm")) << m.dump();
  }
  const auto fit = RunWavefit("fit --method=sequential --markers=" + SyntheticClip() + " " + kModel +
                              " --markerset=" + out + " --out=" + ::testing::TempDir() + "placed_fit");
  EXPECT_EQ(fit.exit_code, 0) << fit.output;
}

TEST(MarkersetCommand, FitNeedsCalibrateForALinksOnlySetAndThenAcceptsIt) {
  const std::string fit_dir = ::testing::TempDir() + "links_only_fit";
  auto result = RunWavefit("fit --method=sequential --markers=" + SyntheticClip() + " " + kModel +
                           " --markerset=" + LinksMap() + " --out=" + fit_dir);
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(CountLines(result.output), 1) << result.output;
  EXPECT_NE(result.output.find(LinksMap() + ":2: offset missing for marker"), std::string::npos) << result.output;
  result = RunWavefit("fit --calibrate --calibration_frames=40 --method=sequential --markers=" + SyntheticClip() + " " +
                      kModel + " --markerset=" + LinksMap() + " --out=" + fit_dir);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("41 marker offsets placed"), std::string::npos) << result.output;
  EXPECT_TRUE(FileExists(fit_dir + "/markerset.csv"));
}

TEST(FitCommand, CalibratesOnSeveralTrialsInTurn) {
  const std::string clip = SyntheticClip();
  const std::string out = ::testing::TempDir() + "two_trial_fit";
  auto result = RunWavefit("fit --calibrate --calibration_frames=30 --method=sequential --markers=" + clip + " " +
                           kModel + " --markerset=" + kSet + " --calibration_markers=" + clip + "," + clip +
                           " --out=" + out);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  int calibrations = 0;
  for (size_t at = result.output.find("\ncalibration: "); at != std::string::npos;
       at = result.output.find("\ncalibration: ", at + 1)) {
    ++calibrations;
  }
  EXPECT_EQ(calibrations, 2) << result.output;
  result = RunWavefit("fit --calibrate --method=sequential --markers=" + clip + " " + kModel + " --markerset=" + kSet +
                      " --calibration_markers=" + clip + ",,x --out=" + out);
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(CountLines(result.output), 1) << result.output;
  EXPECT_NE(result.output.find("--calibration_markers: empty file name"), std::string::npos) << result.output;
}

TEST(MarkersetCommand, BadInputIsAOneLineErrorAndWritesNothing) {
  const std::string out = ::testing::TempDir() + "never_written.csv";
  const std::string clip = SyntheticClip();
  const std::string bad_links = WriteFile("bad_links.csv", "marker,link\nLFWT,no_such_link\n");
  const std::string half = WriteFile("half_links.csv", "marker,link,x,y,z\nLFWT,pelvis,0.1,,\n");
  const std::string truncated = WriteFile("truncated.trc", "PathFileType\t4\t(X/Y/Z)\tt.trc\n");
  struct Case {
    std::string args, expected;
  };
  const Case cases[] = {
      {kModel + " --links=" + LinksMap() + " --out=" + out, "--markers=FILE.c3d|FILE.trc is required"},
      {"--markers=" + clip + " " + kModel + " --out=" + out, "--links=FILE.csv (marker,link[,x,y,z] with the offsets to estimate left empty) or --guess_links is required"},
      {"--markers=" + clip + " " + kModel + " --links=" + LinksMap(), "--out=FILE.csv is required"},
      {"--markers=" + clip + " " + kModel + " --links=" + bad_links + " --out=" + out,
       bad_links + ":2: unknown link 'no_such_link'"},
      {"--markers=" + clip + " " + kModel + " --links=" + half + " --out=" + out,
       half + ":2: missing value in column 'y'"},
      {"--markers=" + truncated + " " + kModel + " --links=" + LinksMap() + " --out=" + out, truncated},
      {"--markers=" + clip + " " + kModel + " --links=" + LinksMap() + " --neutral=" + truncated + " --out=" + out,
       truncated},
      {"--markers=" + clip + " " + kModel + " --links=" + LinksMap() + " --placement_rounds=0 --out=" + out,
       "--placement_rounds must be >= 1, got 0"},
      {"--markers=" + clip + " " + kModel + " --links=" + LinksMap() + " --markerset=" + kSet + " --out=" + out,
       "--markerset is not used here"},
      {"--from_osim=" + half + " " + kModel + " --out=" + out, "--from_osim needs --body_map=CSV"},
      {"--from_osim=" + half + " --body_map=" + SourcePath("configs/marker_maps/opensim_to_performer.csv") + " " +
           kModel + " --out=" + out,
       half + ": not an XML file"},
  };
  for (const Case& c : cases) {
    const auto result = RunWavefit("markerset " + c.args);
    EXPECT_EQ(result.exit_code, 1) << c.args << "\n" << result.output;
    EXPECT_EQ(CountLines(result.output), 1) << result.output;
    EXPECT_NE(result.output.find("wavefit markerset: error: "), std::string::npos) << result.output;
    EXPECT_NE(result.output.find(c.expected), std::string::npos) << result.output;
  }
  EXPECT_FALSE(FileExists(out));
}

}  // namespace
}  // namespace wavefit
