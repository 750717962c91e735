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

// Scaled and re-offset model -> URDF + marker set -> loaded again: the same marker positions at
// random poses, with every body scale 1.
TEST(ModelWriter, WrittenUrdfAndMarkerSetReproduceTheCalibratedModel) {
  Model model = LoadPerformer();
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> scales(model.num_bodies());
  for (double& s : scales) s = 1 + 0.1 * u(rng);
  std::string error;
  ASSERT_TRUE(SetBodyScales(scales, &model, &error)) << error;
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

}  // namespace
}  // namespace wavefit::kinematics
