// The robot stage judged where the motion runs: the G1 profile's export of the first 2 s of CMU
// 85_02, replayed by `wavefit replay` on GMR's G1 MJCF (an independent model of the robot), meets
// the FK, floor and slide targets. Without the stage (--robot_stage=off) the exported robot floats
// about 27 cm above the floor on stretched legs, and this test fails (WAVEFIT_TEST_FIT_FLAGS adds
// flags to the fit: --robot_stage=off shows it).

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace wavefit::testing {
namespace {

nlohmann::json FitAndReplay(const std::string& out, const std::string& extra) {
  const std::string c3d = SharedDataPath("c3d/cmu/85_02.c3d"),
                    mjcf = SharedDataPath("mjcf/unitree_g1/g1_mocap_29dof.xml");
  const CommandResult fit = RunWavefit("fit --flagfile=configs/robots/unitree_g1/cmu41.flags --markers=" + c3d +
                                           " --end=2 --export=mjlab_npz --out=" + out + " " + extra,
                                       SourcePath(""));
  EXPECT_EQ(fit.exit_code, 0) << fit.output;
  const CommandResult replay =
      RunWavefit("replay --mjcf=" + mjcf + " --motion=" + out + "/motion.npz --json=" + out + "/replay.json");
  EXPECT_EQ(replay.exit_code, 0) << replay.output;
  std::ifstream in(out + "/replay.json");
  return nlohmann::json::parse(in, nullptr, false);
}

TEST(RobotStageReplay, G1ExportOfCmu8502StandsOnTheFloorAndAgreesWithMujoco) {
  WAVEFIT_REQUIRE_SHARED_DATA(SharedDataPath("c3d/cmu/85_02.c3d"));
  WAVEFIT_REQUIRE_SHARED_DATA(SharedDataPath("mjcf/unitree_g1/g1_mocap_29dof.xml"));
  const std::string out = ::testing::TempDir() + "robot_stage_g1_8502";
  const nlohmann::json replay = FitAndReplay(out, std::getenv("WAVEFIT_TEST_FIT_FLAGS") ? std::getenv("WAVEFIT_TEST_FIT_FLAGS") : "");
  ASSERT_FALSE(replay.is_discarded());
  // The MJCF and the URDF differ by about 1 mm, 10 mm at the torso.
  EXPECT_LE(replay["fk"]["mean_mm"].get<double>(), 3.0);
  EXPECT_LE(replay["fk"]["max_mm"].get<double>(), 20.0);
  EXPECT_GE(replay["floor"]["median_mm"].get<double>(), -5.0);
  EXPECT_LE(replay["floor"]["median_mm"].get<double>(), 10.0);
  EXPECT_LE(replay["floor"]["fraction_above"].get<double>(), 0.30);
  EXPECT_LE(replay["floor_penetration"]["max_mm"].get<double>(), 10.0);
  EXPECT_GT(replay["slide"]["contact_frames"].get<int>(), 0);
  EXPECT_LE(replay["slide"]["mean_cm"].get<double>(), 1.0);
  EXPECT_LE(replay["self_contacts"]["max_penetration_mm"].get<double>(), 5.0);

  std::ifstream in(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(report.is_discarded());
  ASSERT_TRUE(report.contains("robot_stage"));
  const nlohmann::json& fidelity = report["robot_stage"]["joint_change_rms_deg"];
  EXPECT_LE(fidelity["overall"].get<double>(), 6.0);
  EXPECT_LE(fidelity["arms"].get<double>(), 3.0);
  EXPECT_LE(fidelity["waist"].get<double>(), 3.0);
  EXPECT_EQ(report["limits"]["position_violations"].get<int>(), 0);
  EXPECT_TRUE(FileExists(out + "/first_stage/motion.npz"));
  EXPECT_TRUE(report["first_stage"].contains("physics"));
}

}  // namespace
}  // namespace wavefit::testing
