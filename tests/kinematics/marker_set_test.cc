#include "kinematics/marker_set.h"

#include <gtest/gtest.h>

#include <fstream>

#include "kinematics/urdf_loader.h"

namespace wavefit::kinematics {
namespace {

const char kUrdf[] = R"(<robot name="r">
  <link name="pelvis"/><link name="thigh"/><link name="sensor"/>
  <joint name="hip" type="revolute"><parent link="pelvis"/><child link="thigh"/><origin xyz="0 0.1 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="mount" type="fixed"><parent link="thigh"/><child link="sensor"/><origin xyz="0 0 -0.2" rpy="0 0 3.141592653589793"/></joint>
</robot>)";

Model TestModel() {
  Model model;
  std::string error;
  EXPECT_TRUE(LoadUrdfString(kUrdf, "r.urdf", UrdfOptions(), &model, &error, nullptr)) << error;
  return model;
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// Returns the error of loading `csv` into the test model ("" on success) and checks it is one
// line starting with the path and leaves the model unchanged.
std::string Error(const std::string& name, const std::string& csv) {
  const std::string path = WriteFile(name, csv);
  Model model = TestModel();
  std::string error;
  EXPECT_TRUE(AddMarker("existing", "pelvis", Eigen::Vector3d::Zero(), 1.0, &model, &error))
      << error;
  if (LoadMarkerSet(path, &model, &error)) return "";
  EXPECT_EQ(model.num_markers(), 1) << "model changed on error";
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_EQ(error.rfind(path, 0), 0u) << error;
  return error;
}

TEST(LoadMarkerSet, ReadsMarkersWithOptionalWeightAndComments) {
  const std::string path = WriteFile("good.csv",
                                     "# a comment\n"
                                     "marker,link,x,y,z,weight\n"
                                     "LASI,pelvis,0.1,0.12,0.0,2\n"
                                     "\n"
                                     "  # indented comment\n"
                                     "LTHI,thigh,0.0,0.08,-0.2,\n"
                                     "SENS,sensor,0.01,0,0,0.5\n");
  Model model = TestModel();
  std::string error;
  ASSERT_TRUE(LoadMarkerSet(path, &model, &error)) << error;
  ASSERT_EQ(model.num_markers(), 3);
  EXPECT_EQ(model.FindMarker("LASI"), 0);
  EXPECT_EQ(model.FindMarker("nope"), -1);
  EXPECT_EQ(model.markers()[0].weight, 2.0);
  EXPECT_EQ(model.markers()[1].weight, 1.0);  // empty weight -> 1
  EXPECT_EQ(model.markers()[1].body, model.FindBody("thigh"));
  EXPECT_LT((model.markers()[1].p_BM - Eigen::Vector3d(0, 0.08, -0.2)).norm(), 1e-15);
  // On the merged sensor link: rotated by pi about z and offset by (0, 0, -0.2) in the thigh.
  EXPECT_EQ(model.markers()[2].body, model.FindBody("thigh"));
  EXPECT_LT((model.markers()[2].p_BM - Eigen::Vector3d(-0.01, 0, -0.2)).norm(), 1e-15);
  const std::vector<int> hip_dofs = {0, 1, 2, 3, 4, 5, 6};
  EXPECT_EQ(model.marker_dofs(1), hip_dofs);
  EXPECT_EQ(model.marker_dofs(0).size(), 6u);
}

TEST(LoadMarkerSet, ColumnsInAnyOrderWithoutWeight) {
  const std::string path = WriteFile("reordered.csv", "link,marker,z,y,x\nthigh,M,3,2,1\n");
  Model model = TestModel();
  std::string error;
  ASSERT_TRUE(LoadMarkerSet(path, &model, &error)) << error;
  EXPECT_EQ(model.markers()[0].p_BM, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(model.markers()[0].weight, 1.0);
}

TEST(LoadMarkerSet, ErrorsNameFileAndLine) {
  Model model = TestModel();
  std::string error;
  EXPECT_FALSE(LoadMarkerSet(::testing::TempDir() + "/absent.csv", &model, &error));
  EXPECT_NE(error.find("absent.csv"), std::string::npos) << error;

  std::string e = Error("missing_column.csv", "marker,link,x,y\nA,pelvis,1,2\n");
  EXPECT_NE(e.find("missing column 'z'"), std::string::npos) << e;

  e = Error("unknown_link.csv", "marker,link,x,y,z\nA,pelvis,0,0,0\n# c\nB,shin,0,0,0\n");
  EXPECT_NE(e.find(":4: unknown link 'shin'"), std::string::npos) << e;

  e = Error("duplicate.csv", "marker,link,x,y,z\nA,pelvis,0,0,0\nA,thigh,0,0,0\n");
  EXPECT_NE(e.find(":3: duplicate marker 'A'"), std::string::npos) << e;

  e = Error("duplicate_existing.csv", "marker,link,x,y,z\nexisting,pelvis,0,0,0\n");
  EXPECT_NE(e.find(":2: duplicate marker 'existing'"), std::string::npos) << e;

  e = Error("bad_number.csv", "marker,link,x,y,z\nA,pelvis,0,0.1.2,0\n");
  EXPECT_NE(e.find(":2: bad number '0.1.2' in column 'y'"), std::string::npos) << e;

  e = Error("nan.csv", "marker,link,x,y,z\nA,pelvis,0,nan,0\n");
  EXPECT_NE(e.find(":2: bad number"), std::string::npos) << e;

  e = Error("missing_value.csv", "marker,link,x,y,z\nA,pelvis,0,0\n");
  EXPECT_NE(e.find(":2: missing value in column 'z'"), std::string::npos) << e;

  e = Error("bad_weight.csv", "marker,link,x,y,z,weight\nA,pelvis,0,0,0,heavy\n");
  EXPECT_NE(e.find(":2: bad number 'heavy' in column 'weight'"), std::string::npos) << e;

  e = Error("negative_weight.csv", "marker,link,x,y,z,weight\nA,pelvis,0,0,0,-1\n");
  EXPECT_NE(e.find(":2: negative weight"), std::string::npos) << e;

  e = Error("too_long.csv", "marker,link,x,y,z\nA,pelvis,0,0,0,9\n");
  EXPECT_NE(e.find(":2:"), std::string::npos) << e;

  e = Error("empty.csv", "");
  EXPECT_FALSE(e.empty());
}

TEST(AddMarker, RejectsBadInput) {
  Model model = TestModel();
  std::string error;
  EXPECT_FALSE(AddMarker("", "pelvis", Eigen::Vector3d::Zero(), 1, &model, &error));
  EXPECT_FALSE(AddMarker("a", "nowhere", Eigen::Vector3d::Zero(), 1, &model, &error));
  EXPECT_FALSE(AddMarker("a", "pelvis", Eigen::Vector3d(NAN, 0, 0), 1, &model, &error));
  EXPECT_FALSE(AddMarker("a", "pelvis", Eigen::Vector3d::Zero(), -1, &model, &error));
  EXPECT_TRUE(AddMarker("a", "pelvis", Eigen::Vector3d::Zero(), 0, &model, &error)) << error;
  EXPECT_FALSE(AddMarker("a", "thigh", Eigen::Vector3d::Zero(), 1, &model, &error));
  EXPECT_EQ(model.num_markers(), 1);
}

}  // namespace
}  // namespace wavefit::kinematics
