#include "kinematics/urdf_loader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "tests/test_paths.h"

namespace wavefit::kinematics {
namespace {

using wavefit::testing::SharedDataPath;

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// Loads `xml` from a file; returns the error ("" on success).
std::string LoadError(const std::string& name,
                      const std::string& xml,
                      const UrdfOptions& options = UrdfOptions(),
                      std::vector<std::string>* warnings = nullptr) {
  const std::string path = WriteFile(name, xml);
  Model model;
  std::string error;
  if (LoadUrdf(path, options, &model, &error, warnings)) return "";
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_EQ(error.rfind(path, 0), 0u) << "error does not start with the file name: " << error;
  return error;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string Robot(const std::string& body) {
  return "<robot name=\"r\">\n" + body + "\n</robot>\n";
}

const char kArm[] = R"(
  <link name="base"><inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="upper"/><link name="lower"/><link name="tool"/><link name="plate"/><link name="elbow_pad"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 1"/><axis xyz="0 0 2"/><limit lower="-1" upper="1.5" effort="20" velocity="3"/></joint>
  <joint name="plate_joint" type="fixed"><parent link="base"/><child link="plate"/><origin xyz="0.5 0 0"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0.3 0 0" rpy="0 0 1.5707963267948966"/><axis xyz="0 -1 0"/><limit lower="0" upper="2" effort="10" velocity="4"/></joint>
  <joint name="pad" type="fixed"><parent link="upper"/><child link="elbow_pad"/><origin xyz="0.3 0.05 0" rpy="0.1 0.2 0.3"/></joint>
  <joint name="wrist" type="continuous"><parent link="lower"/><child link="tool"/><origin xyz="0.25 0 0"/><axis xyz="1 0 0"/></joint>
)";

TEST(LoadUrdf, BuildsBodiesJointsAndDofsInDepthFirstFileOrder) {
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString(Robot(kArm), "arm.urdf", UrdfOptions(), &model, &error, nullptr))
      << error;
  EXPECT_EQ(model.num_joints(), 3);
  EXPECT_EQ(model.num_dofs(), 9);
  EXPECT_EQ(model.num_bodies(), 4);
  const std::vector<std::string> expected = {
      "base_rx", "base_ry", "base_rz", "base_x", "base_y", "base_z", "shoulder", "elbow", "wrist"};
  EXPECT_EQ(model.dof_names(), expected);
  EXPECT_EQ(model.body(0).name, "base");
  EXPECT_EQ(model.joint(0).type, JointType::kRevolute);
  EXPECT_EQ(model.joint(2).type, JointType::kContinuous);
  EXPECT_EQ(model.tree_depth(), 3);
  EXPECT_TRUE(model.has_mass());
  EXPECT_DOUBLE_EQ(model.total_mass(), 2.0);
  // Axes are normalised, negative components kept.
  EXPECT_LT((model.joint(0).axis - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);
  EXPECT_LT((model.joint(1).axis - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
  // Limits.
  const JointLimits& shoulder = model.dof_limits(6);
  EXPECT_TRUE(shoulder.has_position && shoulder.has_velocity && shoulder.has_effort);
  EXPECT_EQ(shoulder.lower, -1.0);
  EXPECT_EQ(shoulder.upper, 1.5);
  EXPECT_EQ(shoulder.velocity, 3.0);
  EXPECT_EQ(shoulder.effort, 20.0);
  EXPECT_FALSE(model.dof_limits(8).has_position);  // continuous
  for (int d = 0; d < 6; ++d) EXPECT_FALSE(model.dof_limits(d).has_position);
  EXPECT_EQ(model.FindDof("elbow"), 7);
  EXPECT_EQ(model.FindDof("nope"), -1);
  EXPECT_EQ(model.FindJoint("wrist"), 2);
  EXPECT_EQ(model.FindJoint("pad"), -1);  // fixed joints are not joints of the model
}

TEST(LoadUrdf, MergesFixedJointsIntoTheParentBody) {
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString(Robot(kArm), "arm.urdf", UrdfOptions(), &model, &error, nullptr))
      << error;
  EXPECT_EQ(model.FindBody("plate"), 0);
  EXPECT_EQ(model.FindBody("elbow_pad"), model.FindBody("upper"));
  EXPECT_EQ(model.FindBody("nope"), -1);
  EXPECT_EQ(model.FindLink("nope"), nullptr);
  const LinkFrame* pad = model.FindLink("elbow_pad");
  ASSERT_NE(pad, nullptr);
  EXPECT_LT((pad->X_BL.translation() - Eigen::Vector3d(0.3, 0.05, 0)).norm(), 1e-15);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_LT((pad->X_BL.linear() - R).norm(), 1e-15);
  EXPECT_EQ(model.body(0).merged_links, std::vector<std::string>{"plate"});
  EXPECT_EQ(model.body(model.FindBody("upper")).merged_links,
            std::vector<std::string>{"elbow_pad"});
  // A marker on a merged link is re-expressed in its body.
  ASSERT_TRUE(AddMarker("m", "elbow_pad", Eigen::Vector3d(0.1, 0, 0), 2.0, &model, &error))
      << error;
  const Marker& m = model.markers()[0];
  EXPECT_EQ(m.body, model.FindBody("upper"));
  EXPECT_LT((m.p_BM - (Eigen::Vector3d(0.3, 0.05, 0) + R * Eigen::Vector3d(0.1, 0, 0))).norm(),
            1e-15);
  EXPECT_EQ(m.weight, 2.0);
  // Home poses: elbow frame at (0, 0, 1) + (0.3, 0, 0), rotated 90 degrees about z.
  const Eigen::Isometry3d& X_RL = model.body(model.FindBody("lower")).X_RB;
  EXPECT_LT((X_RL.translation() - Eigen::Vector3d(0.3, 0, 1)).norm(), 1e-15);
}

TEST(LoadUrdf, FixedJointChainCarriesMovableChildren) {
  const std::string xml = Robot(R"(
    <link name="a"/><link name="f1"/><link name="f2"/><link name="b"/>
    <joint name="j1" type="fixed"><parent link="a"/><child link="f1"/><origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/></joint>
    <joint name="j2" type="fixed"><parent link="f1"/><child link="f2"/><origin xyz="1 0 0"/></joint>
    <joint name="m" type="revolute"><parent link="f2"/><child link="b"/><origin xyz="0 0 1"/><axis xyz="1 0 0"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)");
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString(xml, "chain.urdf", UrdfOptions(), &model, &error, nullptr)) << error;
  EXPECT_EQ(model.num_bodies(), 2);
  EXPECT_EQ(model.FindBody("f2"), 0);
  // b sits at a + (1,0,0) + Rz(90)(1,0,0) + (0,0,1) = (1, 1, 1), its x axis along the root's y.
  const Eigen::Isometry3d& X_RB = model.body(1).X_RB;
  EXPECT_LT((X_RB.translation() - Eigen::Vector3d(1, 1, 1)).norm(), 1e-15);
  EXPECT_LT((model.joint(0).xi.tail<3>() - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
}

TEST(LoadUrdf, ExtraElementsAreIgnored) {
  const std::string xml = Robot(R"(
    <mujoco><compiler meshdir="../meshes/"/></mujoco>
    <gazebo reference="a"><material>Gazebo/Grey</material></gazebo>
    <link name="a"/><link name="b"/>
    <frame name="tool_frame" link="b" xyz="0 0 0.1" rpy="0 0 0"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="-1.0 -0.0 -0.0"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <transmission name="t" type="SimpleTransmission"><joint name="j"/><actuator name="m"/></transmission>)");
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString(xml, "extras.urdf", UrdfOptions(), &model, &error, nullptr)) << error;
  EXPECT_EQ(model.num_joints(), 1);
  EXPECT_LT((model.joint(0).axis - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);
}

TEST(LoadUrdf, FloatingRootJointIsDroppedWithAWarning) {
  const std::string xml = Robot(R"(
    <link name="world"/><link name="pelvis"/><link name="leg"/>
    <joint name="float" type="floating"><parent link="world"/><child link="pelvis"/></joint>
    <joint name="hip" type="revolute"><parent link="pelvis"/><child link="leg"/><axis xyz="0 1 0"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)");
  std::vector<std::string> warnings;
  EXPECT_EQ(LoadError("float_root.urdf", xml, UrdfOptions(), &warnings), "");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(Contains(warnings[0], "float")) << warnings[0];
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString(xml, "x", UrdfOptions(), &model, &error, nullptr));
  EXPECT_EQ(model.body(0).name, "pelvis");
  EXPECT_EQ(model.FindBody("world"), -1);
  UrdfOptions strict;
  strict.drop_floating_root_joint = false;
  EXPECT_TRUE(Contains(LoadError("float_root2.urdf", xml, strict), "floating"));
}

TEST(LoadUrdf, MimicOnAMovableJointIsAnErrorOrAWarning) {
  const std::string xml = Robot(R"(
    <link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
      <mimic joint="j1" multiplier="2"/></joint>)");
  const std::string error = LoadError("mimic.urdf", xml);
  EXPECT_TRUE(Contains(error, "j2") && Contains(error, "mimic")) << error;
  UrdfOptions options;
  options.mimic = UrdfOptions::Mimic::kIndependent;
  std::vector<std::string> warnings;
  EXPECT_EQ(LoadError("mimic2.urdf", xml, options, &warnings), "");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(Contains(warnings[0], "j2")) << warnings[0];
}

TEST(LoadUrdf, MimicOnAFixedJointIsIgnoredWithAWarning) {
  const std::string xml = Robot(R"(
    <link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="finger" type="fixed"><parent link="b"/><child link="c"/><mimic joint="j1"/></joint>)");
  std::vector<std::string> warnings;
  EXPECT_EQ(LoadError("mimic_fixed.urdf", xml, UrdfOptions(), &warnings), "");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(Contains(warnings[0], "finger")) << warnings[0];
}

TEST(LoadUrdf, ErrorPathsNameTheFile) {
  Model model;
  std::string error;
  EXPECT_FALSE(LoadUrdf(::testing::TempDir() + "/does_not_exist.urdf", &model, &error));
  EXPECT_TRUE(Contains(error, "does_not_exist.urdf: cannot open")) << error;

  EXPECT_TRUE(Contains(LoadError("empty.urdf", ""), "XML error"));
  EXPECT_TRUE(Contains(
      LoadError("syntax.urdf", "<robot name=\"r\">\n<link name=\"a\">\n</robot>\n"), "XML error"));
  EXPECT_TRUE(Contains(LoadError("not_robot.urdf", "<sdf><model/></sdf>"), "no <robot>"));
  EXPECT_TRUE(Contains(LoadError("missing_link.urdf", Robot(R"(<link name="a"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="ghost"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>)")),
                       "invalid URDF"));
  {
    const std::string e = LoadError("no_limit.urdf", Robot(R"(<link name="a"/><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>)"));
    EXPECT_TRUE(Contains(e, "invalid URDF")) << e;
  }
  EXPECT_TRUE(Contains(LoadError("bad_type.urdf", Robot(R"(<link name="a"/><link name="b"/>
    <joint name="j" type="ball"><parent link="a"/><child link="b"/></joint>)")),
                       "invalid URDF"));
  {
    const std::string e =
        LoadError("floating.urdf", Robot(R"(<link name="a"/><link name="b"/><link name="c"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
      <joint name="f" type="floating"><parent link="b"/><child link="c"/></joint>)"));
    EXPECT_TRUE(Contains(e, "'f' is floating")) << e;
  }
  {
    const std::string e = LoadError("planar.urdf", Robot(R"(<link name="a"/><link name="b"/>
      <joint name="p" type="planar"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>)"));
    EXPECT_TRUE(Contains(e, "'p' is planar")) << e;
  }
  {
    const std::string e = LoadError("zero_axis.urdf", Robot(R"(<link name="a"/><link name="b"/>
      <joint name="z" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>)"));
    EXPECT_TRUE(Contains(e, "zero axis")) << e;
  }
  {
    const std::string e = LoadError("inverted.urdf", Robot(R"(<link name="a"/><link name="b"/>
      <joint name="i" type="revolute"><parent link="a"/><child link="b"/><limit lower="1" upper="-1" effort="1" velocity="1"/></joint>)"));
    EXPECT_TRUE(Contains(e, "lower limit")) << e;
  }
  EXPECT_TRUE(Contains(LoadError("two_roots.urdf", Robot(R"(<link name="a"/><link name="b"/>)")),
                       "invalid URDF"));
}

struct RobotSpec {
  const char* path;
  int joints;
  const char* root;
};

TEST(LoadUrdf, FourRobotsLoadWithTheirJointCountsAndLimits) {
  const RobotSpec robots[] = {{"urdf/unitree_g1/g1_29dof.urdf", 29, "pelvis"},
                              {"urdf/unitree_h1/h1.urdf", 19, "pelvis"},
                              {"urdf/pal_talos/talos_reduced.urdf", 32, "base_link"},
                              {"urdf/bd_atlas/atlas_minimal_contact.urdf", 30, "pelvis"}};
  for (const RobotSpec& robot : robots) {
    const std::string path = SharedDataPath(robot.path);
    WAVEFIT_REQUIRE_SHARED_DATA(path);
    SCOPED_TRACE(robot.path);
    Model model;
    std::string error;
    std::vector<std::string> warnings;
    ASSERT_TRUE(LoadUrdf(path, UrdfOptions(), &model, &error, &warnings)) << error;
    EXPECT_EQ(model.num_joints(), robot.joints);
    EXPECT_EQ(model.num_dofs(), robot.joints + 6);
    EXPECT_EQ(model.num_bodies(), robot.joints + 1);
    EXPECT_EQ(model.body(0).name, robot.root);
    EXPECT_TRUE(model.has_mass());
    std::set<std::string> names(model.dof_names().begin(), model.dof_names().end());
    EXPECT_EQ(names.size(), model.dof_names().size());
    for (const Joint& joint : model.joints()) {
      EXPECT_EQ(joint.type, JointType::kRevolute) << joint.name;
      EXPECT_TRUE(joint.limits.has_position && joint.limits.has_velocity && joint.limits.has_effort)
          << joint.name;
      EXPECT_LT(joint.limits.lower, joint.limits.upper) << joint.name;
      EXPECT_GT(joint.limits.velocity, 0) << joint.name;
      EXPECT_NEAR(joint.axis.norm(), 1.0, 1e-15) << joint.name;
    }
  }
}

TEST(LoadUrdf, RobotSpecificsAreRead) {
  const std::string g1 = SharedDataPath("urdf/unitree_g1/g1_29dof.urdf");
  const std::string atlas = SharedDataPath("urdf/bd_atlas/atlas_minimal_contact.urdf");
  const std::string talos = SharedDataPath("urdf/pal_talos/talos_reduced.urdf");
  WAVEFIT_REQUIRE_SHARED_DATA(g1);
  WAVEFIT_REQUIRE_SHARED_DATA(atlas);
  WAVEFIT_REQUIRE_SHARED_DATA(talos);
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdf(g1, &model, &error)) << error;
  // G1: waist roll/pitch +-0.52 rad; legs first in file order.
  const JointLimits& waist_roll = model.dof_limits(model.FindDof("waist_roll_joint"));
  EXPECT_DOUBLE_EQ(waist_roll.lower, -0.52);
  EXPECT_DOUBLE_EQ(waist_roll.upper, 0.52);
  EXPECT_EQ(model.dof_names()[6], "left_hip_pitch_joint");
  EXPECT_EQ(model.FindBody("head_link"), model.FindBody("torso_link"));

  // Atlas: joints listed alphabetically, axes like "-1.0 -0.0 -0.0".
  ASSERT_TRUE(LoadUrdf(atlas, &model, &error)) << error;
  const Joint& elx = model.joint(model.FindJoint("l_arm_elx"));
  EXPECT_LT((elx.axis - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(elx.limits.lower, 0.0);
  EXPECT_NEAR(elx.limits.upper, 2.35619, 1e-5);
  // Parents precede children whatever the file order.
  for (const Joint& joint : model.joints()) EXPECT_LT(joint.parent_body, joint.child_body);

  // Talos: gripper fingers are fixed joints with <mimic>: warnings, not errors.
  std::vector<std::string> warnings;
  ASSERT_TRUE(LoadUrdf(talos, UrdfOptions(), &model, &error, &warnings)) << error;
  int mimic_warnings = 0;
  for (const std::string& w : warnings) mimic_warnings += Contains(w, "mimic");
  EXPECT_EQ(mimic_warnings, 12);
}

}  // namespace
}  // namespace wavefit::kinematics
