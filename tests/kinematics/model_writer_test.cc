#include "kinematics/model_writer.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "kinematics/forward_kinematics.h"
#include "kinematics/marker_set.h"
#include "kinematics/scaling.h"
#include "kinematics/urdf_loader.h"
#include "tests/test_paths.h"

namespace wavefit::kinematics {
namespace {

using testing::SourcePath;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The markers of `model` as a marker set on the links that carry their bodies, as
// MarkerSetCsvText writes them.
std::vector<MarkerSpec> MarkersOf(const Model& model) {
  std::vector<MarkerSpec> specs;
  for (const Marker& m : model.markers()) {
    MarkerSpec spec;
    spec.name = m.name;
    spec.link = model.body(m.body).name;
    spec.p_LM = m.p_BM;
    spec.weight = m.weight;
    specs.push_back(spec);
  }
  return specs;
}

// `model` -> URDF text -> loaded again with its markers: the same marker positions at random
// poses, with every body scale 1.
void ExpectWrittenUrdfReproduces(const Model& model,
                                 const std::string& source_text,
                                 uint32_t seed) {
  std::string urdf, error;
  ASSERT_TRUE(ScaledUrdfText(model, source_text, &urdf, &error)) << error;
  Model loaded;
  ASSERT_TRUE(LoadUrdfString(urdf, "written.urdf", UrdfOptions(), &loaded, &error, nullptr))
      << error;
  ASSERT_TRUE(AddMarkers(MarkersOf(model), &loaded, &error)) << error;
  ASSERT_EQ(loaded.num_markers(), model.num_markers());
  ASSERT_EQ(loaded.dof_names(), model.dof_names());
  for (double s : loaded.body_scales()) EXPECT_EQ(s, 1.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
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

// Scaled (bodies and joint offsets) and re-offset performer, two markers on every body.
TEST(ScaledUrdfText, ReproducesAScaledAndReoffsetModel) {
  const std::string source = SourcePath("configs/models/performer.urdf");
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdf(source, UrdfOptions(), &model, &error, nullptr)) << error;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<MarkerSpec> markers;
  for (int b = 0; b < model.num_bodies(); ++b) {
    for (int k = 0; k < 2; ++k) {
      MarkerSpec spec;
      spec.name = model.body(b).name + "_" + std::to_string(k);
      spec.link = model.body(b).name;
      spec.p_LM = 0.1 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      markers.push_back(spec);
    }
  }
  ASSERT_TRUE(AddMarkers(markers, &model, &error)) << error;
  std::vector<double> scales(model.num_bodies());
  for (double& s : scales) s = 1 + 0.1 * u(rng);
  ASSERT_TRUE(SetBodyScales(scales, &model, &error)) << error;
  std::vector<double> factors(model.num_joints());
  for (double& f : factors) f = 1 + 0.1 * u(rng);
  ASSERT_TRUE(ScaleJointOffsets(factors, &model, &error)) << error;
  std::vector<Eigen::Vector3d> offsets;
  for (const Marker& m : model.markers())
    offsets.push_back(m.p_BM + 0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  ASSERT_TRUE(SetMarkerOffsets(offsets, &model, &error)) << error;
  ExpectWrittenUrdfReproduces(model, ReadText(source), 3);
  // The same text with CR LF line ends gives the same document.
  std::string crlf;
  for (char c : ReadText(source)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  std::string from_lf, from_crlf;
  ASSERT_TRUE(ScaledUrdfText(model, ReadText(source), &from_lf, &error)) << error;
  ASSERT_TRUE(ScaledUrdfText(model, crlf, &from_crlf, &error)) << error;
  EXPECT_EQ(from_lf, from_crlf);
}

// A movable joint hanging off a link merged by a fixed joint (rotated and offset): its written
// origin is re-expressed in that link's frame.
TEST(ScaledUrdfText, MovableJointBelowAFixedJointIsWrittenInItsParentLinksFrame) {
  const std::string source = R"(<?xml version="1.0"?>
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
  ASSERT_TRUE(LoadUrdfString(source, "fixed_chain.urdf", UrdfOptions(), &model, &error, nullptr))
      << error;
  ASSERT_TRUE(AddMarker("A", "hand", Eigen::Vector3d(0.01, 0.02, -0.05), 1, &model, &error)) << error;
  ASSERT_TRUE(AddMarker("B", "bracket", Eigen::Vector3d(0.03, 0, 0), 1, &model, &error)) << error;
  ASSERT_TRUE(SetBodyScales({1.1, 0.9, 1.0}, &model, &error)) << error;
  ASSERT_TRUE(ScaleJointOffsets({1.2, 0.8}, &model, &error)) << error;
  ExpectWrittenUrdfReproduces(model, source, 5);
}

TEST(ScaledUrdfText, TextThatIsNotTheModelsIsAnError) {
  Model model;
  std::string error, urdf;
  ASSERT_TRUE(LoadUrdfString(
      "<robot name='r'><link name='a'/></robot>", "r.urdf", UrdfOptions(), &model, &error, nullptr))
      << error;
  EXPECT_FALSE(ScaledUrdfText(model, "<robot name='r'><link", &urdf, &error));
  EXPECT_EQ(error.rfind("r.urdf: cannot read as XML", 0), 0u) << error;
  EXPECT_FALSE(ScaledUrdfText(model, "<model/>", &urdf, &error));
  EXPECT_EQ(error, "r.urdf: no <robot> element");
  EXPECT_FALSE(
      ScaledUrdfText(model,
                     "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='fixed'>"
                     "<parent link='x'/><child link='b'/></joint></robot>",
                     &urdf,
                     &error));
  EXPECT_NE(error.find("joint 'j': parent link not in the model"), std::string::npos) << error;
  EXPECT_TRUE(urdf.empty());
}

TEST(MarkerSetCsvText, WritesCommentHeaderAndOneRowPerMarker) {
  Model model;
  std::string error;
  ASSERT_TRUE(
      LoadUrdf(SourcePath("configs/models/performer.urdf"), UrdfOptions(), &model, &error, nullptr))
      << error;
  MarkerSpec a;
  a.name = "A";
  a.link = "pelvis";
  a.p_LM = Eigen::Vector3d(0.1, 0, -1.0 / 3);
  MarkerSpec b;
  b.name = "B";
  b.link = "l_femur";
  b.p_LM = Eigen::Vector3d(0, 0.05, -0.2);
  b.weight = 0.5;
  ASSERT_TRUE(AddMarkers({a, b}, &model, &error)) << error;
  // The stiffness column comes from the map by marker name; a marker it does not name gets none.
  EXPECT_EQ(MarkerSetCsvText(model, {{"A", 2.5}, {"absent", 1.0}}, "a comment\non two lines"),
            "# a comment\n"
            "# on two lines\n"
            "marker,link,x,y,z,weight,stiffness\n"
            "A,pelvis,0.1,0,-0.333333333,1,2.5\n"
            "B,l_femur,0,0.05,-0.2,0.5,\n");
  EXPECT_EQ(MarkerSetCsvText(Model(), {}, ""), "marker,link,x,y,z,weight,stiffness\n");
}

}  // namespace
}  // namespace wavefit::kinematics
