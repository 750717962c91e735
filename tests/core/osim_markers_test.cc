#include "core/setup/osim_markers.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/fit/model_files.h"
#include "core/io/marker_set_table.h"
#include "kinematics/urdf_loader.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

kinematics::Model Performer() {
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdf(testing::SourcePath("configs/models/performer.urdf"), kinematics::UrdfOptions(),
                                   &model, &error, nullptr))
      << error;
  return model;
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::map<std::string, std::string> BodyMap() {
  std::map<std::string, std::string> map;
  std::string error;
  EXPECT_TRUE(ReadOsimBodyMap(testing::SourcePath("configs/marker_maps/opensim_to_performer.csv"), &map, &error))
      << error;
  return map;
}

// OpenSim 4.x: ground -> pelvis (at the origin) -> femur_r (hip 0.08 right, 0.07 down) -> tibia_r
// (0.4 down) -> calcn_r (0.05 back, 0.04 down of the tibia's end), all Y up.
const char k4x[] = R"(<OpenSimDocument Version="40000"><Model name="m">
 <BodySet><objects><Body name="pelvis"/><Body name="femur_r"/><Body name="tibia_r"/><Body name="calcn_r"/></objects></BodySet>
 <JointSet><objects>
  <FreeJoint name="ground_pelvis"><socket_parent_frame>ground_offset</socket_parent_frame><socket_child_frame>pelvis_offset</socket_child_frame>
   <frames><PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
   <PhysicalOffsetFrame name="pelvis_offset"><socket_parent>/bodyset/pelvis</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames></FreeJoint>
  <CustomJoint name="hip_r"><socket_parent_frame>pelvis_offset</socket_parent_frame><socket_child_frame>femur_r_offset</socket_child_frame>
   <frames><PhysicalOffsetFrame name="pelvis_offset"><socket_parent>/bodyset/pelvis</socket_parent><translation>0 -0.07 0.08</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
   <PhysicalOffsetFrame name="femur_r_offset"><socket_parent>/bodyset/femur_r</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames></CustomJoint>
  <PinJoint name="knee_r"><socket_parent_frame>femur_offset</socket_parent_frame><socket_child_frame>tibia_offset</socket_child_frame>
   <frames><PhysicalOffsetFrame name="femur_offset"><socket_parent>/bodyset/femur_r</socket_parent><translation>0 -0.4 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
   <PhysicalOffsetFrame name="tibia_offset"><socket_parent>/bodyset/tibia_r</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames></PinJoint>
  <WeldJoint name="sub_r"><socket_parent_frame>t_offset</socket_parent_frame><socket_child_frame>c_offset</socket_child_frame>
   <frames><PhysicalOffsetFrame name="t_offset"><socket_parent>/bodyset/tibia_r</socket_parent><translation>-0.05 -0.44 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
   <PhysicalOffsetFrame name="c_offset"><socket_parent>/bodyset/calcn_r</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames></WeldJoint>
 </objects></JointSet>
 <MarkerSet><objects>
  <Marker name="RTHI"><socket_parent_frame>/bodyset/femur_r</socket_parent_frame><location>0.01 -0.2 0.07</location></Marker>
  <Marker name="RHEE"><socket_parent_frame>/bodyset/calcn_r</socket_parent_frame><location>-0.03 0.01 0</location></Marker>
  <Marker name="SACR"><socket_parent_frame>/bodyset/pelvis</socket_parent_frame><location>-0.15 0.05 0</location></Marker>
 </objects></MarkerSet></Model></OpenSimDocument>)";

TEST(ConvertOsimMarkers, Version4FramesChainsAndTheRootReference) {
  const kinematics::Model model = Performer();
  const std::map<std::string, std::string> map = {
      {"pelvis", "pelvis"}, {"femur_r", "r_femur"}, {"tibia_r", "r_tibia"}, {"calcn_r", "r_tibia"}};
  std::vector<OsimMarkerRow> rows;
  std::string error;
  ASSERT_TRUE(ConvertOsimMarkers(WriteFile("m4.osim", k4x), "", map, model, &rows, &error)) << error;
  ASSERT_EQ(rows.size(), 3u);
  // (x, y, z) OpenSim -> (x, -z, y).
  EXPECT_EQ(rows[0].link, "r_femur");
  EXPECT_TRUE(rows[0].p_BM.isApprox(Eigen::Vector3d(0.01, -0.07, -0.2))) << rows[0].p_BM.transpose();
  // The calcaneus maps to the tibia: expressed there first.
  EXPECT_EQ(rows[1].link, "r_tibia");
  EXPECT_TRUE(rows[1].p_BM.isApprox(Eigen::Vector3d(-0.08, 0, -0.43))) << rows[1].p_BM.transpose();
  // Root: relative to its one mapped child joint centre (our right hip at y = -0.085, z = 0).
  EXPECT_EQ(rows[2].link, "pelvis");
  EXPECT_TRUE(rows[2].p_BM.isApprox(Eigen::Vector3d(-0.15, -0.085 + 0.08, 0.05 + 0.07))) << rows[2].p_BM.transpose();
}

TEST(ConvertOsimMarkers, OpenSim3ModelConvertsOntoThePerformerAndLoads) {
  const std::string osim = testing::SharedDataPath("opensim/core_ik_test/subject01_simbody.osim");
  WAVEFIT_REQUIRE_SHARED_DATA(osim);
  kinematics::Model model = Performer();
  std::vector<OsimMarkerRow> rows;
  std::string error;
  ASSERT_TRUE(ConvertOsimMarkers(osim, "", BodyMap(), model, &rows, &error)) << error;
  ASSERT_EQ(rows.size(), 39u);
  // Another subject's registered gait2354 model against the shipped Hamner set (converted from
  // the Hamner model): the pelvis landmarks within 2 cm, every shared marker on the same link.
  std::vector<io::MarkerSetRow> hamner;
  ASSERT_TRUE(io::ReadMarkerSetTable(testing::SourcePath("configs/markersets/performer_hamner.csv"), &hamner, &error));
  int shared = 0;
  for (const OsimMarkerRow& row : rows) {
    for (const io::MarkerSetRow& h : hamner) {
      if (h.marker != row.marker || h.link == "head") continue;  // gait2354 has its head on the torso
      ++shared;
      EXPECT_EQ(row.link, h.link) << row.marker;
      if (row.link == "pelvis") {
        EXPECT_LT((row.p_BM - *h.p_LM).norm(), 0.02) << row.marker;
      }
      EXPECT_LT((row.p_BM - *h.p_LM).norm(), 0.08) << row.marker;
    }
  }
  EXPECT_EQ(shared, 30);
  std::string text = "marker,link,x,y,z\n";
  for (const OsimMarkerRow& row : rows) {
    text += row.marker + "," + row.link + "," + std::to_string(row.p_BM.x()) + "," + std::to_string(row.p_BM.y()) +
            "," + std::to_string(row.p_BM.z()) + "\n";
  }
  ASSERT_TRUE(LoadMarkerSet(WriteFile("subject01_converted.csv", text), &model, &error)) << error;
  EXPECT_EQ(model.num_markers(), 39);
}

TEST(ConvertOsimMarkers, BadInputIsAnErrorNamingTheFile) {
  const kinematics::Model model = Performer();
  std::vector<OsimMarkerRow> rows;
  std::string error;
  const std::map<std::string, std::string> map = {{"pelvis", "pelvis"}};
  const std::string not_xml = WriteFile("not.osim", "<Model><unclosed>");
  EXPECT_FALSE(ConvertOsimMarkers(not_xml, "", map, model, &rows, &error));
  EXPECT_EQ(error.rfind(not_xml + ": not an XML file", 0), 0u) << error;
  const std::string empty = WriteFile("empty.osim", "<Model/>");
  EXPECT_FALSE(ConvertOsimMarkers(empty, "", map, model, &rows, &error));
  EXPECT_EQ(error, empty + ": no <Marker> elements");
  const std::string four = WriteFile("m4_unmapped.osim", k4x);
  EXPECT_FALSE(ConvertOsimMarkers(four, "", map, model, &rows, &error));
  EXPECT_EQ(error, four + ": marker 'RTHI' is on OpenSim body 'femur_r', which the body map does not list");
  const std::string bad = WriteFile("bad_location.osim", "<Model><Marker name=\"A\"><body>pelvis</body><location>1 2</location></Marker></Model>");
  EXPECT_FALSE(ConvertOsimMarkers(bad, "", map, model, &rows, &error));
  EXPECT_NE(error.find("marker 'A' needs a name, a body and a location of 3 numbers"), std::string::npos) << error;
  EXPECT_FALSE(ConvertOsimMarkers(four, "", {{"pelvis", "pelvis"}, {"femur_r", "no_link"}}, model, &rows, &error));
  EXPECT_NE(error.find("'no_link', which is not in the model"), std::string::npos) << error;
  std::map<std::string, std::string> body_map;
  const std::string bad_map = WriteFile("bad_map.csv", "body,link\npelvis,pelvis\n");
  EXPECT_FALSE(ReadOsimBodyMap(bad_map, &body_map, &error));
  EXPECT_EQ(error, bad_map + ": header must be osim_body,link");
}

}  // namespace
}  // namespace wavefit::core
