// End to end: the CMU capture 85_02 fitted with the Unitree G1 model, the CMU 41-marker set on G1
// and the per-link scales to the subject (configs/markersets/g1_cmu41.csv,
// configs/robots/unitree_g1/scales_cmu.csv), at a robot control rate.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace wavefit {
namespace {

using testing::FileExists;
using testing::RunWavefit;
using testing::SharedDataPath;
using testing::SourcePath;

const char* kG1Joints[] = {
    "left_hip_pitch_joint",     "left_hip_roll_joint",       "left_hip_yaw_joint",       "left_knee_joint",
    "left_ankle_pitch_joint",   "left_ankle_roll_joint",     "right_hip_pitch_joint",    "right_hip_roll_joint",
    "right_hip_yaw_joint",      "right_knee_joint",          "right_ankle_pitch_joint",  "right_ankle_roll_joint",
    "waist_yaw_joint",          "waist_roll_joint",          "waist_pitch_joint",        "left_shoulder_pitch_joint",
    "left_shoulder_roll_joint", "left_shoulder_yaw_joint",   "left_elbow_joint",         "left_wrist_roll_joint",
    "left_wrist_pitch_joint",   "left_wrist_yaw_joint",      "right_shoulder_pitch_joint", "right_shoulder_roll_joint",
    "right_shoulder_yaw_joint", "right_elbow_joint",         "right_wrist_roll_joint",   "right_wrist_pitch_joint",
    "right_wrist_yaw_joint"};

std::string FirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

std::string G1Fit(const std::string& out, const std::string& extra) {
  const std::string clip = SharedDataPath("c3d/cmu/85_02.c3d");
  return "fit --markers=" + clip + " --end=1 --model=" + SourcePath("configs/robots/unitree_g1/g1_29dof.urdf") +
         " --markerset=" + SourcePath("configs/markersets/g1_cmu41.csv") +
         " --link_scales=" + SourcePath("configs/robots/unitree_g1/scales_cmu.csv") + " --rate=500 --out=" + out +
         " " + extra;
}

TEST(RobotFit, CmuClipOnG1GivesUrdfJointTrajectoryWithinLimits) {
  WAVEFIT_REQUIRE_SHARED_DATA(SharedDataPath("c3d/cmu/85_02.c3d"));
  const std::string out = ::testing::TempDir() + "robot_fit_g1";
  const auto result = RunWavefit(G1Fit(out, "--export=unitree_csv"));
  ASSERT_EQ(result.exit_code, 0) << result.output;

  // trajectory.csv: time, the six base coordinates, then G1's joints in URDF order.
  std::string expected = "time,base_rx,base_ry,base_rz,base_x,base_y,base_z";
  for (const char* joint : kG1Joints) expected += std::string(",") + joint;
  EXPECT_EQ(FirstLine(out + "/trajectory.csv"), expected);

  std::ifstream report_file(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  ASSERT_TRUE(report.contains("limits"));
  const nlohmann::json& limits = report["limits"];
  EXPECT_EQ(limits["rate_hz"].get<double>(), 500);
  EXPECT_EQ(limits["joints"].size(), 29u);
  EXPECT_TRUE(limits["joints"].contains("left_knee_joint"));
  const double kHalfDegree = 0.5 * M_PI / 180;
  EXPECT_LE(limits["worst_position_violation"].get<double>(), kHalfDegree) << limits["worst_joint"];
  for (const auto& [name, joint] : limits["joints"].items()) {
    EXPECT_LE(joint["worst_position_violation"].get<double>(), kHalfDegree) << name;
    EXPECT_TRUE(joint.contains("max_abs_velocity")) << name;
  }
  // A plausible fit of the real capture with the scaled robot (measured 24 mm).
  EXPECT_LT(report["marker_rms_m"].get<double>(), 0.04);
  // The CMU clip is gap-filled: its data-quality section lists no dropouts and, for a model that
  // fits it to 24 mm, no label swaps.
  ASSERT_TRUE(report.contains("data_quality"));
  EXPECT_EQ(report["data_quality"]["counts"]["dropouts"], 0) << report["data_quality"].dump();
  EXPECT_EQ(report["data_quality"]["counts"]["swaps"], 0) << report["data_quality"].dump();

  // unitree.csv: one row per output sample, 3 + 4 + 29 values.
  std::ifstream csv(out + "/unitree.csv");
  std::string line;
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    if (rows == 1) {
      int commas = 0;
      for (char c : line) commas += c == ',';
      EXPECT_EQ(commas + 1, 36);
    }
  }
  EXPECT_EQ(rows, limits["samples"].get<int>());
}

TEST(RobotFit, ScaleMappingPutsEveryJointInsideItsRange) {
  WAVEFIT_REQUIRE_SHARED_DATA(SharedDataPath("c3d/cmu/85_02.c3d"));
  const std::string out = ::testing::TempDir() + "robot_fit_g1_mapped";
  const auto result = RunWavefit(G1Fit(out, "--joint_limits=none --limit_mapping=scale --method=bspline --level=3"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream report_file(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["limits"]["mapping"], "scale");
  EXPECT_EQ(report["limits"]["position_violations"].get<int>(), 0);
  // The mapped trajectory's own marker error is reported beside the fit's.
  EXPECT_TRUE(report["limits"]["mapped_marker_rms_m"].is_number());
}

TEST(RobotFit, CmuClipOnH1WithoutWristsOrAnkleRollStillFits) {
  WAVEFIT_REQUIRE_SHARED_DATA(SharedDataPath("c3d/cmu/85_02.c3d"));
  const std::string out = ::testing::TempDir() + "robot_fit_h1";
  const auto result = RunWavefit("fit --markers=" + SharedDataPath("c3d/cmu/85_02.c3d") + " --end=1 --model=" +
                                 SourcePath("configs/robots/unitree_h1/h1.urdf") +
                                 " --markerset=" + SourcePath("configs/markersets/h1_cmu41.csv") +
                                 " --link_scales=" + SourcePath("configs/robots/unitree_h1/scales_cmu.csv") +
                                 " --rate=500 --export=unitree_csv --out=" + out);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream report_file(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["limits"]["joints"].size(), 19u);
  EXPECT_LE(report["limits"]["worst_position_violation"].get<double>(), 0.5 * M_PI / 180);
  // Every marker, including those on the wristless forearm and the one-axis ankle, has an error
  // in the first (scaled) fit; the robot's own report measures its keypoints instead.
  std::ifstream first_file(out + "/first_stage/report.json");
  const nlohmann::json first = nlohmann::json::parse(first_file);
  EXPECT_EQ(first["per_marker_rms_m"].size(), 41u);
  EXPECT_TRUE(first["per_marker_rms_m"]["LWRB"].is_number());
  EXPECT_LT(first["marker_rms_m"].get<double>(), 0.05);
  EXPECT_TRUE(report["robot_stage"].is_object());
  std::ifstream csv(out + "/unitree.csv");
  std::string line;
  std::getline(csv, line);
  int commas = 0;
  for (char c : line) commas += c == ',';
  EXPECT_EQ(commas + 1, 7 + 19);
}

// The profile command of the README's Robots section: one flag file says model, marker set, scales, limits and export.
TEST(RobotFit, ProfileFlagFilesAreTheWholeCommand) {
  for (const std::string robot : {"unitree_g1", "unitree_h1"}) {
    const std::string out = ::testing::TempDir() + "profile_" + robot;
    const auto result = RunWavefit("fit --flagfile=configs/robots/" + robot +
                                       "/cmu41.flags --markers=data/cmu_85_02.c3d --end=1 --out=" + out,
                                   SourcePath(""));
    ASSERT_EQ(result.exit_code, 0) << robot << "\n" << result.output;
    EXPECT_EQ(result.output.find("marker distances differ"), std::string::npos) << "the profile's scales fit CMU 85";
    EXPECT_TRUE(FileExists(out + "/unitree.csv")) << robot;
    std::ifstream report_file(out + "/report.json");
    const auto report = nlohmann::json::parse(report_file);
    EXPECT_LT(report["marker_rms_m"].get<double>(), 0.035) << robot;
    EXPECT_EQ(report["limits"]["position_violations"].get<int>(), 0) << robot;
    // The physical terms are on in the profiles: the feet slide less than without them.
    const std::vector<std::string> terms = report["options"]["terms"];
    for (const char* term : {"foot_contact", "self_collision", "joint_velocity_limit"})
      EXPECT_NE(std::find(terms.begin(), terms.end(), term), terms.end()) << robot << " " << term;
    EXPECT_LT(report["physics"]["worst_ground_penetration_mm"].get<double>(), 10) << robot;
    EXPECT_EQ(report["physics"]["velocity_violations"].get<int>(), 0) << robot;
    const auto off = RunWavefit("fit --flagfile=configs/robots/" + robot +
                                    "/cmu41.flags --markers=data/cmu_85_02.c3d --end=1 --foot_contact=none --out=" +
                                    out + "_off",
                                SourcePath(""));
    ASSERT_EQ(off.exit_code, 0) << robot << "\n" << off.output;
    std::ifstream off_file(out + "_off/report.json");
    const auto off_report = nlohmann::json::parse(off_file);
    EXPECT_LT(report["physics"]["mean_stance_slide_cm"].get<double>(),
              0.8 * off_report["physics"]["mean_stance_slide_cm"].get<double>())
        << robot;
  }
}

TEST(RobotFit, RejectsUnknownMappingAndExport) {
  const auto mapping = RunWavefit("fit --markers=x.c3d --model=x.urdf --markerset=x.csv --out=x --limit_mapping=clip");
  EXPECT_NE(mapping.exit_code, 0);
  EXPECT_NE(mapping.output.find("--limit_mapping"), std::string::npos) << mapping.output;
  const auto format = RunWavefit("fit --markers=x.c3d --model=x.urdf --markerset=x.csv --out=x --export=bvh");
  EXPECT_NE(format.exit_code, 0);
  EXPECT_NE(format.output.find("--export"), std::string::npos) << format.output;
}

}  // namespace
}  // namespace wavefit
