#include "tools/replay/replay.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "tests/replay/biped_fixture.h"
#include "tools/replay/robot_model.h"

namespace wavefit::replay {
namespace {

using testing::BipedFrames;
using testing::FootCentre;
using testing::kFoot;

class BipedReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    InstallMujocoMessageHandlers();
    // One folder per test: ctest runs the tests of this file in parallel.
    const std::string dir = ::testing::TempDir() + "biped_replay_" +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name() + "/";
    ASSERT_EQ(std::system(("mkdir -p '" + dir + "'").c_str()), 0);
    testing::WriteText(dir + "biped.xml", testing::BipedMjcf());
    std::string error;
    ASSERT_TRUE(io::WriteNpz(dir + "biped.npz", testing::BipedMotionArrays(), &error)) << error;
    ASSERT_TRUE(LoadRobotModel(dir + "biped.xml", &robot_, &error)) << error;
    std::vector<std::string> warnings;
    ASSERT_TRUE(ReadMotion(dir + "biped.npz", &motion_, &warnings, &error)) << error;
    ASSERT_TRUE(
        Replay(robot_.model.get(), robot_.floor_geom, motion_, ReplayOptions(), &report_, &error))
        << error;
  }
  RobotModel robot_;
  Motion motion_;
  ReplayReport report_;
};

TEST_F(BipedReplay, FkAgreementFindsTheOffsetBodyAndSkipsTheGhost) {
  EXPECT_EQ(report_.fk.bodies_compared, 3);
  EXPECT_NEAR(report_.fk.max_m, 0.003, 1e-6);
  EXPECT_EQ(report_.fk.worst_body, "leg_r");
  EXPECT_EQ(report_.fk.worst_frame, 1);
  // Every other sample agrees (the turned frame 5 included, so the quaternion is read wxyz).
  EXPECT_NEAR(report_.fk.mean_m, 0.003 / (3 * 6), 1e-6);
  ASSERT_FALSE(report_.warnings.empty());
  EXPECT_NE(report_.warnings[0].find("ghost"), std::string::npos) << report_.warnings[0];
}

TEST_F(BipedReplay, LowestPointIsTheLowestFootOrTheTorso) {
  ASSERT_EQ(report_.floor.height_m.size(), 6u);
  for (size_t k = 0; k < 6; ++k) {
    const testing::BipedFrame f = BipedFrames()[k];
    const double expected = std::min(
        {FootCentre(f, true).z() - kFoot, FootCentre(f, false).z() - kFoot, f.p.z() - 0.1});
    EXPECT_NEAR(report_.floor.height_m[k], expected, 1e-6) << k;
  }
  EXPECT_NEAR(report_.floor.height_m[2], -0.010, 1e-9);
  EXPECT_EQ(report_.floor.geoms, 3);
  EXPECT_EQ(report_.floor.frames_above, 3);  // frames 3, 4, 5 above 20 mm
  EXPECT_NEAR(report_.floor.fraction_above, 0.5, 1e-12);
  // Sorted heights -0.010, 0.001, 0.001, 0.050, 0.050, h5: median between the 3rd and 4th.
  EXPECT_NEAR(report_.floor.median_m, (0.001 + 0.050) / 2, 1e-6);
  EXPECT_NEAR(report_.floor.p10_m, -0.010 + 0.5 * 0.011, 1e-6);
}

TEST_F(BipedReplay, PenetrationIsMujocosDeepestFloorContact) {
  EXPECT_NEAR(report_.penetration.max_m, 0.010, 1e-6);
  EXPECT_EQ(report_.penetration.worst_frame, 2);
  EXPECT_EQ(report_.penetration.frames_in_contact, 1);  // 1 mm above is no contact for MuJoCo
  EXPECT_TRUE(report_.penetration.worst_geom == "foot_l" ||
              report_.penetration.worst_geom == "foot_r");
}

TEST_F(BipedReplay, SlideCountsOnlyFramePairsInContact) {
  // Frames 0-1: both feet touch and move 2 cm; frames 1-2: they sink straight down.
  EXPECT_EQ(report_.slide.samples, 4);
  EXPECT_NEAR(report_.slide.max_m, 0.02, 1e-6);
  EXPECT_NEAR(report_.slide.total_m, 0.04, 1e-6);
  EXPECT_NEAR(report_.slide.mean_m, 0.01, 1e-6);
  EXPECT_EQ(report_.slide.worst_frame, 1);
}

TEST_F(BipedReplay, SelfContactIsTheFeetMeetingNotTheTorsoTheyHangFrom) {
  EXPECT_EQ(report_.self_contacts.frames, 1);
  EXPECT_EQ(report_.self_contacts.worst_frame, 4);
  const testing::BipedFrame f = BipedFrames()[4];
  const double expected = 2 * kFoot - (FootCentre(f, true) - FootCentre(f, false)).norm();
  EXPECT_NEAR(report_.self_contacts.max_penetration_m, expected, 1e-5);
  EXPECT_EQ(report_.self_contacts.worst_pair, "foot_l / foot_r");
}

TEST_F(BipedReplay, JointsOutOfRangeWithAutolimits) {
  EXPECT_EQ(report_.joints_checked, 2);
  ASSERT_EQ(report_.joints_out_of_range.size(), 2u);
  EXPECT_EQ(report_.joints_out_of_range[0].name, "hip_roll_l");
  EXPECT_EQ(report_.joints_out_of_range[0].frames_out, 1);
  EXPECT_NEAR(report_.joints_out_of_range[0].worst_excess_rad, 0.3, 1e-6);
  EXPECT_EQ(report_.joints_out_of_range[1].name, "hip_roll_r");
  EXPECT_NEAR(report_.joints_out_of_range[1].worst_excess_rad, 0.2, 1e-6);
  EXPECT_EQ(report_.joints_out_of_range[1].worst_frame, 5);
}

TEST(Replay, UnknownJointsAreNamed) {
  InstallMujocoMessageHandlers();
  const std::string path = ::testing::TempDir() + "biped_names.xml";
  testing::WriteText(path, testing::BipedMjcf());
  RobotModel robot;
  std::string error;
  ASSERT_TRUE(LoadRobotModel(path, &robot, &error)) << error;
  Motion motion;
  motion.num_frames = 1;
  motion.joint_names = {"hip_roll_l", "knee_l", "ankle_l"};
  motion.joint_pos = Eigen::MatrixXd::Zero(1, 3);
  motion.body_names = {"base"};
  motion.body_pos = Eigen::MatrixXd::Zero(1, 3);
  motion.body_quat = Eigen::MatrixXd::Zero(1, 4);
  motion.body_quat(0, 0) = 1;
  ReplayReport report;
  EXPECT_FALSE(
      Replay(robot.model.get(), robot.floor_geom, motion, ReplayOptions(), &report, &error));
  EXPECT_EQ(error, "2 joints the model lacks: knee_l, ankle_l");
}

TEST(Replay, AddsAFloorWhenTheModelHasNone) {
  InstallMujocoMessageHandlers();
  std::string mjcf = testing::BipedMjcf("autolimits=\"true\"");
  mjcf.erase(mjcf.find("    <geom name=\"floor\""),
             mjcf.find("<body name=\"base\"") - mjcf.find("    <geom name=\"floor\""));
  const std::string path = ::testing::TempDir() + "biped_nofloor.xml";
  testing::WriteText(path, mjcf);
  RobotModel robot;
  std::string error;
  ASSERT_TRUE(LoadRobotModel(path, &robot, &error)) << error;
  ASSERT_GE(robot.floor_geom, 0);
  EXPECT_STREQ(mj_id2name(robot.model.get(), mjOBJ_GEOM, robot.floor_geom), "wavefit_floor");
  ASSERT_EQ(robot.warnings.size(), 1u);
  EXPECT_EQ(robot.warnings[0], "no floor plane in the worldbody: added one at z = 0");
}

}  // namespace
}  // namespace wavefit::replay
