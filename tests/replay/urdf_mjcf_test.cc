#include "tools/replay/urdf_mjcf.h"

#include <gtest/gtest.h>

#include "tests/test_paths.h"
#include "tools/replay/robot_model.h"

namespace wavefit::replay {
namespace {

constexpr char kUrdf[] = R"(<robot name="r">
  <link name="base"><visual><geometry><mesh filename="package://r/base.stl"/></geometry></visual>
    <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="leg"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="leg"><collision><geometry><mesh filename="leg.stl"/></geometry></collision>
    <collision><origin xyz="0 0 -0.3"/><geometry><sphere radius="0.05"/></geometry></collision></link>
</robot>
)";

TEST(UrdfForMujoco, DropsVisualsAndMeshCollisionsAndFindsTheRoot) {
  std::string stripped, root, error;
  std::vector<std::string> warnings;
  ASSERT_TRUE(StripUrdfForMujoco(kUrdf, &stripped, &root, &warnings, &error)) << error;
  EXPECT_EQ(root, "base");
  EXPECT_EQ(stripped.find("<visual"), std::string::npos);
  EXPECT_EQ(stripped.find("mesh"), std::string::npos);
  EXPECT_NE(stripped.find("<box"), std::string::npos);
  EXPECT_NE(stripped.find("<sphere"), std::string::npos);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("1 <visual>"), std::string::npos);
  EXPECT_NE(warnings[1].find("1 mesh <collision>"), std::string::npos);
}

TEST(UrdfForMujoco, AWorldOfLinksThatAreAllChildrenHasNoRoot) {
  std::string stripped, root, error;
  std::vector<std::string> warnings;
  EXPECT_FALSE(StripUrdfForMujoco(R"(<robot><link name="a"/><joint name="j" type="fixed"><parent link="a"/>
    <child link="a"/></joint></robot>)", &stripped, &root, &warnings, &error));
  EXPECT_EQ(error, "no root link (every link is some joint's child)");
}

TEST(UrdfForMujoco, TheRootGetsAFreeJoint) {
  std::string freed, error;
  ASSERT_TRUE(FreeTheRoot("<mujoco><worldbody><geom size=\"1\"/><body name=\"leg\"/></worldbody></mujoco>", "base",
                          &freed, &error));
  EXPECT_EQ(freed, "<mujoco><worldbody>\n<body name=\"base\"><freejoint name=\"base_free\"/><geom size=\"1\"/>"
                   "<body name=\"leg\"/></body>\n</worldbody></mujoco>");
  EXPECT_FALSE(FreeTheRoot("<mujoco/>", "base", &freed, &error));
}

// The H1 profile's URDF replays as MuJoCo compiles it: a free root named after its root link.
TEST(UrdfForMujoco, TheH1UrdfLoadsWithAFreePelvisOnAFloor) {
  RobotModel robot;
  std::string error;
  ASSERT_TRUE(LoadRobotModel(testing::SourcePath("configs/robots/unitree_h1/h1.urdf"), &robot, &error)) << error;
  const mjModel* m = robot.model.get();
  ASSERT_GT(m->njnt, 1);
  EXPECT_EQ(m->jnt_type[0], mjJNT_FREE);
  EXPECT_STREQ(mj_id2name(m, mjOBJ_BODY, m->jnt_bodyid[0]), "pelvis");
  EXPECT_GE(robot.floor_geom, 0);
  EXPECT_GE(mj_name2id(m, mjOBJ_JOINT, "left_knee_joint"), 0);
}

}  // namespace
}  // namespace wavefit::replay
