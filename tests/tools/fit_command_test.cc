#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>

#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace wavefit {
namespace {

using testing::CountLines;
using testing::FileExists;
using testing::RunWavefit;
using testing::SourcePath;

const std::string kModel = "--model=" + SourcePath("configs/models/performer.urdf") +
                           " --markerset=" + SourcePath("configs/markersets/performer_cmu41.csv");

// A short synthetic capture made by `wavefit synth`, once per test binary.
std::string SyntheticClip() {
  static const std::string dir = ::testing::TempDir() + "fit_command_synth";
  static bool made = false;
  if (!made) {
    const auto result = RunWavefit("synth " + kModel + " --duration=1 --noise_mm=0.5 --occlusion_rate=0.5 --out=" + dir);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    made = true;
  }
  return dir + "/markers.trc";
}

TEST(FitCommand, WritesEveryOutputFile) {
  const std::string out = ::testing::TempDir() + "fit_out";
  const auto result = RunWavefit("fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --rate=200");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const char* name : {"trajectory.csv", "trajectory_vel.csv", "trajectory_acc.csv", "coefficients.json",
                           "report.json", "markers_fit.trc"}) {
    EXPECT_TRUE(FileExists(out + "/" + name)) << name;
  }
  std::ifstream report_file(out + "/report.json");
  const auto report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["method"], "wavelet");
  EXPECT_EQ(report["frames"], 61);
  EXPECT_LT(report["marker_rms_m"].get<double>(), 0.002);
  EXPECT_EQ(report["per_frame_error_m"].size(), 61u);
  EXPECT_GE(report["rounds"].size(), 1u);
  // --rate=200 over 1 s: 201 rows plus the header, named like the model's DOFs.
  std::ifstream csv(out + "/trajectory.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("time,base_rx,base_ry,base_rz,base_x,base_y,base_z,", 0), 0u) << header;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 201);
}

TEST(FitCommand, TrustFlagsWriteTheirSectionsAndTheStandardDeviations) {
  const std::string out = ::testing::TempDir() + "fit_trust";
  const auto result = RunWavefit("fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out +
                                 " --lambda=auto --self_check=2 --uncertainty --rate=100");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream report_file(out + "/report.json");
  const auto report = nlohmann::json::parse(report_file);
  ASSERT_TRUE(report.contains("lambda_selection"));
  const auto& window = report["lambda_selection"]["windows"][0];
  EXPECT_EQ(window["lambdas"].size(), window["criterion_m2"].size());
  EXPECT_GT(window["lambda"].get<double>(), 0);
  ASSERT_TRUE(report.contains("self_check"));
  EXPECT_EQ(report["self_check"]["spans"].size(), 3u);
  EXPECT_GT(report["self_check"]["samples"].get<int>(), 0);
  ASSERT_TRUE(report.contains("uncertainty"));
  EXPECT_EQ(report["uncertainty"]["max_sigma"].size(), report["dofs"].get<size_t>());
  // The same header and rows as trajectory.csv.
  std::ifstream q(out + "/trajectory.csv"), sigma(out + "/trajectory_std.csv");
  std::string q_header, sigma_header;
  std::getline(q, q_header);
  std::getline(sigma, sigma_header);
  EXPECT_EQ(sigma_header, q_header);
  int q_rows = 0, sigma_rows = 0;
  for (std::string line; std::getline(q, line);) ++q_rows;
  for (std::string line; std::getline(sigma, line);) ++sigma_rows;
  EXPECT_EQ(sigma_rows, q_rows);
  EXPECT_EQ(q_rows, 101);
}

TEST(FitCommand, TrustFlagsRejectBadValues) {
  for (const std::string& flags : {std::string("--lambda=often"), std::string("--self_check=-1"),
                                   std::string("--lambda=auto --lambda_criterion=guess"),
                                   std::string("--uncertainty --method=sequential")}) {
    const std::string out = ::testing::TempDir() + "fit_trust_bad";
    const auto result = RunWavefit("fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " " + flags);
    EXPECT_NE(result.exit_code, 0) << flags;
    EXPECT_NE(result.output.find("error"), std::string::npos) << flags << ": " << result.output;
  }
}

TEST(FitCommand, EveryMethodAndPresetRuns) {
  for (const std::string& flags : std::vector<std::string>{"--method=sequential", "--method=bspline --level=4",
                                  "--flagfile=" + SourcePath("configs/fast.flags"),
                                  "--flagfile=" + SourcePath("configs/default.flags"),
                                  "--trust_region=dogleg --dogleg=subspace",
                                  "--robust_loss=huber --block_layout=dof"}) {
    const std::string out = ::testing::TempDir() + "fit_methods";
    const auto result = RunWavefit("fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " " + flags);
    EXPECT_EQ(result.exit_code, 0) << flags << "\n" << result.output;
  }
}

// A 4 s clip at 30 Hz in 2 s windows with 0.5 s overlap: ceil(3.5 / 1.5) = 3 windows.
TEST(FitCommand, LongClipIsFittedInWindowsIntoOneTrajectory) {
  const std::string dir = ::testing::TempDir() + "fit_command_windows";
  const auto synth = RunWavefit("synth " + kModel + " --duration=4 --synth_rate=30 --noise_mm=0.5 --out=" + dir);
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  const std::string out = dir + "/fit";
  const auto result = RunWavefit("fit --markers=" + dir + "/markers.trc " + kModel + " --out=" + out +
                                 " --window_seconds=2 --window_overlap_seconds=0.5");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (int i = 1; i <= 3; ++i) {
    EXPECT_NE(result.output.find("window " + std::to_string(i) + "/3: "), std::string::npos) << result.output;
  }
  EXPECT_EQ(result.output.find("round 0:"), std::string::npos) << "one progress line per window, not per round";
  std::ifstream report_file(out + "/report.json");
  const auto report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["frames"], 121);
  EXPECT_EQ(report["per_frame_error_m"].size(), 121u);
  EXPECT_LT(report["marker_rms_m"].get<double>(), 0.002);
  ASSERT_EQ(report["windows"].size(), 3u);
  EXPECT_EQ(report["windows"][0]["first_frame"], 0);
  EXPECT_EQ(report["windows"][2]["last_frame"], 120);
  for (const auto& window : report["windows"]) {
    EXPECT_GE(window["rounds"].get<int>(), 1);
    EXPECT_LT(window["marker_rms_m"].get<double>(), 0.002);
  }
  std::ifstream coefficients_file(out + "/coefficients.json");
  const auto coefficients = nlohmann::json::parse(coefficients_file);
  EXPECT_EQ(coefficients["representation"], "windows");
  EXPECT_EQ(coefficients["windows"].size(), 3u);
  EXPECT_EQ(coefficients["blends_s"].size(), 2u);

  // --window_seconds=0: the same clip as one window.
  const auto single = RunWavefit("fit --markers=" + dir + "/markers.trc " + kModel + " --out=" + out +
                                 " --window_seconds=0 --max_rounds=1");
  ASSERT_EQ(single.exit_code, 0) << single.output;
  EXPECT_EQ(single.output.find("window 1/"), std::string::npos) << single.output;
  std::ifstream single_file(out + "/coefficients.json");
  EXPECT_EQ(nlohmann::json::parse(single_file)["representation"], "multiresolution");
}

// A model far from the performer's size is named before the fit, with the fix.
TEST(FitCommand, WarnsWhenTheModelIsScaledAwayFromTheCapture) {
  const std::string out = ::testing::TempDir() + "fit_scaled";
  const auto scaled = RunWavefit("fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out +
                                 " --scale=0.7 --method=sequential");
  ASSERT_EQ(scaled.exit_code, 0) << scaled.output;
  EXPECT_NE(scaled.output.find("warning: the capture's marker distances differ from the model's"), std::string::npos)
      << scaled.output;
  EXPECT_NE(scaled.output.find("--link_scales"), std::string::npos) << scaled.output;
  const auto same = RunWavefit("fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --method=sequential");
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_EQ(same.output.find("marker distances differ"), std::string::npos) << same.output;
}

// A model 10 % too large for the capture: the loop stops on model error and says why.
TEST(FitCommand, ReportSaysWhyTheLoopStopped) {
  const std::string out = ::testing::TempDir() + "fit_stop";
  const auto result = RunWavefit("fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --scale=1.1 --robot_stage=off");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find(", stop: "), std::string::npos) << result.output;
  std::ifstream report_file(out + "/report.json");
  const auto rounds = nlohmann::json::parse(report_file)["rounds"];
  ASSERT_GE(rounds.size(), 1u);
  int adding = 0;
  for (const auto& round : rounds) adding += round["added"].get<int>() > 0;
  EXPECT_LE(adding, 1);
  ASSERT_TRUE(rounds.back().contains("stop"));
  EXPECT_FALSE(rounds.back()["stop"].get<std::string>().empty());
}

TEST(FitCommand, TwoThreadsWriteTheSameTrajectoryBytes) {
  const std::string one = ::testing::TempDir() + "fit_threads1", two = ::testing::TempDir() + "fit_threads2";
  for (const auto& [out, threads] : {std::pair<std::string, int>{one, 1}, {two, 2}}) {
    const auto result = RunWavefit("fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out +
                                   " --num_threads=" + std::to_string(threads));
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  for (const char* name : {"trajectory.csv", "coefficients.json", "markers_fit.trc"}) {
    std::ifstream a(one + "/" + name), b(two + "/" + name);
    const std::string text_a((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
    const std::string text_b((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
    EXPECT_FALSE(text_a.empty()) << name;
    EXPECT_TRUE(text_a == text_b) << name;
  }
}

TEST(FitCommand, ReportsDataQualityAndWritesTheCleanedCapture) {
  const std::string dir = ::testing::TempDir() + "fit_command_corrupted";
  const auto synth = RunWavefit("synth " + kModel + " --duration=2 --noise_mm=0.5 --label_swaps=2 --swap_s=0.3 "
                                "--outlier_fraction=0.01 --outlier_mm=100 --seed=4 --out=" + dir);
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  const std::string out = ::testing::TempDir() + "fit_quality";
  const std::string clean = out + "_clean.trc";
  const auto result = RunWavefit("fit --markers=" + dir + "/markers.trc " + kModel + " --out=" + out +
                                 " --robust_loss=cauchy --clean_markers=" + clean);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("data quality: "), std::string::npos) << result.output;
  std::ifstream report_file(out + "/report.json");
  const auto quality = nlohmann::json::parse(report_file)["data_quality"];
  std::ifstream synth_file(dir + "/synth.json");
  const auto truth = nlohmann::json::parse(synth_file);
  EXPECT_EQ(quality["swaps"].size(), truth["swaps"].size()) << quality["swaps"].dump();
  // Outliers: at least 90 % of the displaced samples found, and at least 90 % of those reported real.
  std::set<std::pair<std::string, int>> displaced, reported;
  for (const auto& o : truth["outliers"]) displaced.insert({o["marker"].get<std::string>(), o["frame"].get<int>()});
  for (const auto& o : quality["outliers"]) reported.insert({o["marker"].get<std::string>(), o["frame"].get<int>()});
  int right = 0;
  for (const auto& key : reported) right += displaced.count(key);
  EXPECT_GE(right, 0.9 * displaced.size()) << quality["outliers"].dump();
  EXPECT_GE(right, 0.9 * reported.size()) << quality["outliers"].dump();
  EXPECT_EQ(quality["counts"]["whole_clip_dropouts"], 0);
  // The cleaned capture has the same markers and frames and fewer visible samples (the outliers).
  auto visible_samples = [](const std::string& path) {
    std::ifstream trc(path);
    std::string line;
    int numbers = 0, nans = 0;
    for (int row = 0; std::getline(trc, line); ++row) {
      if (row < 6) continue;
      std::istringstream fields(line);
      std::string field;
      while (std::getline(fields, field, '\t')) {
        ++numbers;
        nans += field == "NaN" || field == "nan";
      }
    }
    return numbers - nans;
  };
  ASSERT_TRUE(FileExists(clean));
  auto text = [](const std::string& path) {
    std::ifstream file(path);
    return std::string(std::istreambuf_iterator<char>(file), {});
  };
  EXPECT_EQ(CountLines(text(clean)), CountLines(text(dir + "/markers.trc")));
  EXPECT_EQ(visible_samples(dir + "/markers.trc") - visible_samples(clean),
            3 * static_cast<int>(quality["outliers"].size()));
  // A path that cannot be written is an error naming it (after the fit's progress lines), and no
  // report is left.
  const std::string failed = ::testing::TempDir() + "fit_quality_failed";
  const auto bad = RunWavefit("fit --markers=" + dir + "/markers.trc " + kModel + " --out=" + failed +
                              " --method=sequential --clean_markers=/nonexistent/dir/clean.trc");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  const std::string last_line = bad.output.substr(bad.output.rfind('\n', bad.output.size() - 2) + 1);
  EXPECT_EQ(last_line.rfind("wavefit fit: error: /nonexistent/dir/clean.trc", 0), 0u) << bad.output;
  EXPECT_FALSE(FileExists(failed + "/report.json"));
}

TEST(FitCommand, BadInputIsOneLineErrorWithoutOutput) {
  const std::string out = ::testing::TempDir() + "fit_bad";
  const std::string bad_trc = ::testing::TempDir() + "bad.trc";
  std::ofstream(bad_trc) << "PathFileType\t4\n garbage\n";
  const std::string unknown_markers = ::testing::TempDir() + "unknown.trc";
  std::ofstream(unknown_markers)
      << "PathFileType\t4\t(X/Y/Z)\tu.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
         "OrigDataStartFrame\tOrigNumFrames\n60\t60\t2\t1\tmm\t60\t1\t2\nFrame#\tTime\tNOPE\t\t\n\t\tX1\tY1\tZ1\n\n"
         "1\t0\t1\t2\t3\n2\t0.0166667\t1\t2\t3\n";
  struct Case {
    std::string args;
    std::string expect;  // a piece of the message
  };
  const Case cases[] = {
      {"fit " + kModel + " --out=" + out, "--markers"},
      {"fit --markers=/nonexistent.c3d " + kModel + " --out=" + out, "/nonexistent.c3d"},
      {"fit --markers=" + bad_trc + " " + kModel + " --out=" + out, bad_trc},
      {"fit --markers=" + unknown_markers + " " + kModel + " --out=" + out, unknown_markers},
      {"fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --degree=9", "--degree"},
      {"fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --lambda=nan", "--lambda"},
      {"fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --method=magic", "--method"},
      {"fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --linear_solver=qr", "--linear_solver"},
      {"fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --smooth_order=5", "smooth_order"},
      {"fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --start=5", ""},
      {"fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --window_seconds=-1", "--window_seconds"},
      {"fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --window_seconds=4 --window_overlap_seconds=2",
       "--window_overlap_seconds"},
      {"fit --markers=" + SyntheticClip() + " " + kModel + " --out=" + out + " --window_overlap_seconds=0", "--window_overlap_seconds"},
      {"fit --markers=" + SyntheticClip() + " --model=/nonexistent.urdf --markerset=x.csv --out=" + out, "/nonexistent.urdf"},
  };
  for (const Case& c : cases) {
    const auto result = RunWavefit(c.args);
    EXPECT_NE(result.exit_code, 0) << c.args << "\n" << result.output;
    EXPECT_LT(result.exit_code, 128) << "crashed: " << c.args << "\n" << result.output;
    EXPECT_EQ(CountLines(result.output), 1) << c.args << "\n" << result.output;
    EXPECT_NE(result.output.find(c.expect), std::string::npos) << c.args << "\n" << result.output;
    EXPECT_FALSE(FileExists(out + "/report.json")) << c.args;
  }
}

}  // namespace
}  // namespace wavefit
