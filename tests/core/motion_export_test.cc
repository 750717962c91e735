#include "core/export/motion_export.h"

#include <gtest/gtest.h>

#include <fstream>

#include "kinematics/urdf_loader.h"

namespace wavefit::core {
namespace {

// root -> {a -> c, b}: depth-first is root, a, c, b; breadth-first root, a, b, c.
kinematics::Model Branching() {
  const std::string xml = R"(<robot name="r">
  <link name="root"/><link name="a"/><link name="b"/><link name="c"/>
  <joint name="j_a" type="revolute"><parent link="root"/><child link="a"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="3" effort="1"/></joint>
  <joint name="j_c" type="revolute"><parent link="a"/><child link="c"/><origin xyz="0 0 -0.3"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" velocity="3" effort="1"/></joint>
  <joint name="j_b" type="prismatic"><parent link="root"/><child link="b"/><origin xyz="0 0.2 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="3" effort="1"/></joint>
</robot>)";
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdfString(xml, "branching.urdf", kinematics::UrdfOptions(), &model, &error, nullptr))
      << error;
  return model;
}

std::vector<std::string> Names(const kinematics::Model& model, const std::vector<int>& bodies) {
  std::vector<std::string> names;
  for (int b : bodies) names.push_back(model.body(b).name);
  return names;
}

TEST(MotionExport, ParsesAListOfExportsAndNamesTheFirstUnknownOne) {
  std::vector<ExportFormat> formats;
  std::string bad;
  ASSERT_TRUE(ParseExportList("mjlab_npz,opensim_mot,unitree_csv,mjlab_npz", &formats, &bad));
  EXPECT_EQ(formats, (std::vector<ExportFormat>{ExportFormat::kMjlabNpz, ExportFormat::kOpensimMot,
                                                ExportFormat::kUnitreeCsv}));
  ASSERT_TRUE(ParseExportList("none", &formats, &bad));
  EXPECT_TRUE(formats.empty());
  ASSERT_TRUE(ParseExportList("", &formats, &bad));
  EXPECT_TRUE(formats.empty());
  EXPECT_FALSE(ParseExportList("unitree_csv,bvh,fbx", &formats, &bad));
  EXPECT_EQ(bad, "bvh");
  EXPECT_FALSE(ParseExportList("unitree_csv,", &formats, &bad));
  EXPECT_FALSE(ParseExportList(",unitree_csv", &formats, &bad));
  EXPECT_EQ(bad, "");
}

TEST(MotionExport, ParsesOrders) {
  BodyOrder body = BodyOrder::kDepthFirst;
  EXPECT_TRUE(ParseBodyOrder("breadth_first", &body));
  EXPECT_EQ(body, BodyOrder::kBreadthFirst);
  EXPECT_FALSE(ParseBodyOrder("BFS", &body));
  QuaternionOrder quaternion = QuaternionOrder::kXyzw;
  EXPECT_TRUE(ParseQuaternionOrder("wxyz", &quaternion));
  EXPECT_EQ(quaternion, QuaternionOrder::kWxyz);
  EXPECT_FALSE(ParseQuaternionOrder("zyxw", &quaternion));
}

TEST(MotionExport, BodiesInDepthAndBreadthFirstOrder) {
  const kinematics::Model model = Branching();
  EXPECT_EQ(Names(model, OrderedBodies(model, BodyOrder::kDepthFirst)),
            (std::vector<std::string>{"root", "a", "c", "b"}));
  EXPECT_EQ(Names(model, OrderedBodies(model, BodyOrder::kBreadthFirst)),
            (std::vector<std::string>{"root", "a", "b", "c"}));
}

TEST(MotionExport, NpzNeedsAWholeFps) {
  ExportOptions options;
  std::string error;
  EXPECT_TRUE(CheckExportRate(options, 59.94, &error));  // no npz requested
  options.formats = {ExportFormat::kMjlabNpz};
  EXPECT_TRUE(CheckExportRate(options, 50, &error));
  EXPECT_FALSE(CheckExportRate(options, 59.94, &error));
  EXPECT_NE(error.find("59.94"), std::string::npos) << error;
  EXPECT_FALSE(CheckExportRate(options, 0, &error));
}

TEST(MotionExport, MotHasDegreesForAnglesAndMetresForTranslations) {
  const kinematics::Model model = Branching();
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(2, model.num_dofs());
  // DOFs in depth-first order: j_a, j_c (revolute), j_b (prismatic).
  ASSERT_EQ(model.dof_names(), (std::vector<std::string>{"base_rx", "base_ry", "base_rz", "base_x", "base_y",
                                                         "base_z", "j_a", "j_c", "j_b"}));
  q.row(1) << M_PI / 2, 0, 0, 1.5, 0, 0, M_PI, -M_PI / 4, 0.25;
  const std::string path = ::testing::TempDir() + "motion_export_test.mot";
  std::string error;
  ASSERT_TRUE(WriteOpensimMot(path, model, {0.0, 0.5}, q, &error)) << error;
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) last = line;
  EXPECT_EQ(last, "0.5\t90\t0\t0\t1.5\t0\t0\t180\t-45\t0.25");
  EXPECT_FALSE(WriteOpensimMot(::testing::TempDir() + "no_such_dir/x.mot", model, {0.0, 0.5}, q, &error));
  EXPECT_NE(error.find("no_such_dir/x.mot"), std::string::npos) << error;
}

}  // namespace
}  // namespace wavefit::core
