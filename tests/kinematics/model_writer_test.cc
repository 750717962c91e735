#include "kinematics/model_writer.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "kinematics/forward_kinematics.h"
#include "kinematics/marker_set.h"
#include "kinematics/scaling.h"
#include "kinematics/urdf_loader.h"
#include "tests/test_paths.h"

namespace wavefit::kinematics {
namespace {

using testing::SourcePath;

Model LoadPerformer() {
  Model model;
  std::string error;
  EXPECT_TRUE(LoadUrdf(SourcePath("configs/models/performer.urdf"), UrdfOptions(), &model, &error, nullptr)) << error;
  EXPECT_TRUE(LoadMarkerSet(SourcePath("configs/markersets/performer_cmu41.csv"), &model, &error)) << error;
  return model;
}

// Scaled (bodies and joint offsets) and re-offset model -> URDF + marker set -> loaded again: the same marker positions at
// random poses, with every body scale 1.
TEST(ModelWriter, WrittenUrdfAndMarkerSetReproduceTheCalibratedModel) {
  Model model = LoadPerformer();
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> scales(model.num_bodies());
  for (double& s : scales) s = 1 + 0.1 * u(rng);
  std::string error;
  ASSERT_TRUE(SetBodyScales(scales, &model, &error)) << error;
  std::vector<double> factors(model.num_joints());
  for (double& f : factors) f = 1 + 0.1 * u(rng);
  ASSERT_TRUE(ScaleJointOffsets(factors, &model, &error)) << error;
  std::vector<Eigen::Vector3d> offsets;
  for (const Marker& m : model.markers()) offsets.push_back(m.p_BM + 0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  ASSERT_TRUE(SetMarkerOffsets(offsets, &model, &error)) << error;

  const std::string urdf = ::testing::TempDir() + "written.urdf";
  const std::string csv = ::testing::TempDir() + "written.csv";
  ASSERT_TRUE(WriteScaledUrdf(model, urdf, &error)) << error;
  ASSERT_TRUE(WriteMarkerSet(model, csv, "a comment\non two lines", &error)) << error;
  Model loaded;
  ASSERT_TRUE(LoadUrdf(urdf, UrdfOptions(), &loaded, &error, nullptr)) << error;
  ASSERT_TRUE(LoadMarkerSet(csv, &loaded, &error)) << error;
  ASSERT_EQ(loaded.num_markers(), model.num_markers());
  ASSERT_EQ(loaded.dof_names(), model.dof_names());
  for (double s : loaded.body_scales()) EXPECT_EQ(s, 1.0);
  std::vector<Eigen::Vector3d> expected, found;
  for (int state = 0; state < 5; ++state) {
    Eigen::VectorXd q(model.num_dofs());
    for (int i = 0; i < q.size(); ++i) q[i] = u(rng);
    MarkerPositions(model, q, &expected);
    MarkerPositions(loaded, q, &found);
    for (int j = 0; j < model.num_markers(); ++j) {
      EXPECT_LT((expected[j] - found[j]).norm(), 1e-7) << model.markers()[j].name;
    }
  }
}

TEST(ModelWriter, ModelWithoutSourceFileIsAnError) {
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString("<robot name='r'><link name='a'/></robot>", "", UrdfOptions(), &model, &error, nullptr))
      << error;
  EXPECT_FALSE(WriteScaledUrdf(model, ::testing::TempDir() + "never.urdf", &error));
  EXPECT_NE(error.find("not loaded from a file"), std::string::npos) << error;
  EXPECT_FALSE(testing::FileExists(::testing::TempDir() + "never.urdf"));
}

TEST(ModelWriter, StiffnessColumnRoundTrips) {
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdf(SourcePath("configs/models/performer.urdf"), UrdfOptions(), &model, &error, nullptr)) << error;
  const std::string in = ::testing::TempDir() + "stiff_in.csv";
  std::ofstream(in) << "marker,link,x,y,z,stiffness\nA,pelvis,0.1,0,0,2.5\nB,l_femur,0,0.05,-0.2,\n";
  ASSERT_TRUE(LoadMarkerSet(in, &model, &error)) << error;
  EXPECT_EQ(model.markers()[0].stiffness, 2.5);
  EXPECT_LT(model.markers()[1].stiffness, 0);  // not given
  const std::string out = ::testing::TempDir() + "stiff_out.csv";
  ASSERT_TRUE(WriteMarkerSet(model, out, "", &error)) << error;
  Model again;
  ASSERT_TRUE(LoadUrdf(SourcePath("configs/models/performer.urdf"), UrdfOptions(), &again, &error, nullptr)) << error;
  ASSERT_TRUE(LoadMarkerSet(out, &again, &error)) << error;
  EXPECT_EQ(again.markers()[0].stiffness, 2.5);
  EXPECT_LT(again.markers()[1].stiffness, 0);
  const std::string bad = ::testing::TempDir() + "stiff_bad.csv";
  std::ofstream(bad) << "marker,link,x,y,z,stiffness\nA,pelvis,0.1,0,0,-1\n";
  Model other = again;
  EXPECT_FALSE(LoadMarkerSet(bad, &other, &error));
  EXPECT_NE(error.find(bad + ":2: negative stiffness"), std::string::npos) << error;
}

// A movable joint hanging off a link merged by a fixed joint (rotated and offset): its written
// origin is re-expressed in that link's frame.
TEST(ModelWriter, MovableJointBelowAFixedJointIsWrittenInItsParentLinksFrame) {
  const std::string source = ::testing::TempDir() + "fixed_chain.urdf";
  std::ofstream(source) << R"(<?xml version="1.0"?>
<robot name="fixed_chain">
  <link name="base"/><link name="bracket"/><link name="arm"/><link name="hand"/>
  <joint name="mount" type="fixed">
    <parent link="base"/><child link="bracket"/><origin xyz="0.1 0.05 0.2" rpy="0.3 -0.2 0.5"/>
  </joint>
  <joint name="swing" type="revolute">
    <parent link="bracket"/><child link="arm"/><origin xyz="0 0.1 -0.05" rpy="0 0.4 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="arm"/><child link="hand"/><origin xyz="0 0 -0.3"/>
    <axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
</robot>
)";
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdf(source, UrdfOptions(), &model, &error, nullptr)) << error;
  ASSERT_TRUE(AddMarker("A", "hand", Eigen::Vector3d(0.01, 0.02, -0.05), 1, &model, &error)) << error;
  ASSERT_TRUE(AddMarker("B", "bracket", Eigen::Vector3d(0.03, 0, 0), 1, &model, &error)) << error;
  ASSERT_TRUE(SetBodyScales({1.1, 0.9, 1.0}, &model, &error)) << error;
  ASSERT_TRUE(ScaleJointOffsets({1.2, 0.8}, &model, &error)) << error;
  const std::string urdf = ::testing::TempDir() + "fixed_chain_written.urdf";
  const std::string csv = ::testing::TempDir() + "fixed_chain_written.csv";
  ASSERT_TRUE(WriteScaledUrdf(model, urdf, &error)) << error;
  ASSERT_TRUE(WriteMarkerSet(model, csv, "", &error)) << error;
  Model loaded;
  ASSERT_TRUE(LoadUrdf(urdf, UrdfOptions(), &loaded, &error, nullptr)) << error;
  ASSERT_TRUE(LoadMarkerSet(csv, &loaded, &error)) << error;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> expected, found;
  for (int state = 0; state < 5; ++state) {
    Eigen::VectorXd q(model.num_dofs());
    for (int i = 0; i < q.size(); ++i) q[i] = u(rng);
    MarkerPositions(model, q, &expected);
    MarkerPositions(loaded, q, &found);
    for (int j = 0; j < model.num_markers(); ++j) EXPECT_LT((expected[j] - found[j]).norm(), 1e-7);
  }
}

}  // namespace
}  // namespace wavefit::kinematics
