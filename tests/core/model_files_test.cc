#include "core/fit/model_files.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <random>

#include "core/fit/load_observations.h"
#include "core/io/marker_matching.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/marker_set.h"
#include "kinematics/scaling.h"
#include "kinematics/urdf_loader.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

using kinematics::Model;
using testing::SourcePath;

// pelvis -> thigh (+ fixed sensor, rotated by pi about z) -> shank, pelvis -> torso.
const char kUrdf[] = R"(<robot name="r">
  <link name="pelvis"/><link name="thigh"/><link name="sensor"/><link name="shank"/><link name="torso"/>
  <joint name="hip" type="revolute"><parent link="pelvis"/><child link="thigh"/><origin xyz="0 0.1 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="mount" type="fixed"><parent link="thigh"/><child link="sensor"/><origin xyz="0 0 -0.2" rpy="0 0 3.141592653589793"/></joint>
  <joint name="knee" type="revolute"><parent link="thigh"/><child link="shank"/><origin xyz="0 0 -0.4"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="2" effort="1" velocity="1"/></joint>
  <joint name="lumbar" type="revolute"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0.1"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

Model TestModel() {
  Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdfString(
      kUrdf, "r.urdf", kinematics::UrdfOptions(), &model, &error, nullptr))
      << error;
  EXPECT_TRUE(
      kinematics::AddMarker("existing", "pelvis", Eigen::Vector3d::Zero(), 1.0, &model, &error))
      << error;
  return model;
}

// The error of loading marker set `csv` into the test model ("" on success), checked to be one
// line starting with the path and to leave the model and the stiffness unchanged.
std::string MarkerSetError(const std::string& name, const std::string& csv) {
  const std::string path = WriteFile(name, csv);
  Model model = TestModel();
  std::string error;
  std::map<std::string, double> stiffness = {{"existing", 7.0}};
  if (LoadMarkerSet(path, &model, &error, nullptr, &stiffness)) return "";
  EXPECT_EQ(model.num_markers(), 1) << "model changed on error";
  EXPECT_EQ(stiffness, (std::map<std::string, double>{{"existing", 7.0}})) << "stiffness changed on error";
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_EQ(error.rfind(path, 0), 0u) << error;
  return error;
}

TEST(LoadMarkerSet, ReadsMarkersWithWeightStiffnessAndComments) {
  const std::string path = WriteFile("good.csv",
                                     "# a comment\n"
                                     "marker,link,x,y,z,weight,stiffness\n"
                                     "LASI,pelvis,0.1,0.12,0.0,2,\n"
                                     "\n"
                                     "LTHI,thigh,0.0,0.08,-0.2,,3.5\n"
                                     "SENS,sensor,0.01,0,0,0.5,\n");
  Model model = TestModel();
  std::string error;
  std::map<std::string, double> stiffness;
  ASSERT_TRUE(LoadMarkerSet(path, &model, &error, nullptr, &stiffness)) << error;
  ASSERT_EQ(model.num_markers(), 4);
  EXPECT_EQ(model.FindMarker("LASI"), 1);
  EXPECT_EQ(model.markers()[1].weight, 2.0);
  EXPECT_EQ(model.markers()[2].weight, 1.0);  // empty weight -> 1
  // Only the markers given a stiffness are named: the others take the calibration's default.
  EXPECT_EQ(stiffness, (std::map<std::string, double>{{"LTHI", 3.5}}));
  EXPECT_EQ(model.markers()[3].body, model.FindBody("thigh"));
  EXPECT_LT((model.markers()[3].p_BM - Eigen::Vector3d(-0.01, 0, -0.2)).norm(), 1e-15);
}

TEST(LoadMarkerSet, ErrorsNameFileAndLine) {
  Model model = TestModel();
  std::string error;
  EXPECT_FALSE(LoadMarkerSet(::testing::TempDir() + "/absent.csv", &model, &error));
  EXPECT_NE(error.find("absent.csv"), std::string::npos) << error;
  struct Case {
    const char* name;
    const char* csv;
    const char* expected;
  };
  const Case cases[] = {
      {"missing_column.csv", "marker,link,x,y\nA,pelvis,1,2\n", "missing column 'z'"},
      {"unknown_link.csv",
       "marker,link,x,y,z\nA,pelvis,0,0,0\n# c\nB,shin,0,0,0\n",
       ":4: unknown link 'shin' for marker 'B'"},
      {"duplicate.csv",
       "marker,link,x,y,z\nA,pelvis,0,0,0\nA,thigh,0,0,0\n",
       ":3: duplicate marker 'A'"},
      {"duplicate_existing.csv",
       "marker,link,x,y,z\nB,thigh,0,0,0\nexisting,pelvis,0,0,0\n",
       ":3: duplicate marker 'existing'"},
      {"bad_number.csv",
       "marker,link,x,y,z\nA,pelvis,0,0.1.2,0\n",
       ":2: bad number '0.1.2' in column 'y'"},
      {"nan.csv", "marker,link,x,y,z\nA,pelvis,0,nan,0\n", ":2: bad number"},
      {"missing_value.csv", "marker,link,x,y,z\nA,pelvis,0,0\n", ":2: missing value in column 'z'"},
      {"links_only.csv",
       "marker,link,x,y,z\nA,pelvis,0,0,0\nB,thigh,,,\n",
       ":3: offset missing for marker 'B'"},
      {"bad_weight.csv",
       "marker,link,x,y,z,weight\nA,pelvis,0,0,0,heavy\n",
       ":2: bad number 'heavy' in column 'weight'"},
      {"negative_weight.csv",
       "marker,link,x,y,z,weight\nA,pelvis,0,0,0,-1\n",
       ":2: negative weight"},
      {"negative_stiffness.csv",
       "marker,link,x,y,z,stiffness\nA,pelvis,0,0,0,-1\n",
       ":2: negative stiffness"},
      {"too_long.csv", "marker,link,x,y,z\nA,pelvis,0,0,0,9\n", ":2:"},
  };
  for (const Case& c : cases) {
    const std::string e = MarkerSetError(c.name, c.csv);
    EXPECT_NE(e.find(c.expected), std::string::npos) << c.name << ": " << e;
  }
  EXPECT_FALSE(MarkerSetError("empty.csv", "").empty());
}

TEST(LoadMarkerSet, LinksOnlyRowsStartAtTheirSegmentCentreWhenAskedFor) {
  const std::string path = WriteFile("links_only_ok.csv", "marker,link,x,y,z\nA,pelvis,0.1,0,0\nB,thigh,,,\nC,torso,,,\n");
  Model model = TestModel();
  std::string error;
  std::vector<std::string> links_only;
  ASSERT_TRUE(LoadMarkerSet(path, &model, &error, &links_only)) << error;
  EXPECT_EQ(links_only, (std::vector<std::string>{"B", "C"}));
  ASSERT_EQ(model.num_markers(), 4);
  EXPECT_TRUE(model.markers()[1].p_BM.isApprox(Eigen::Vector3d(0.1, 0, 0)));
  // No inertials in this URDF: the thigh's bone runs to the knee, the torso (a leaf) gets a
  // quarter of its distance from the pelvis origin beyond its own.
  EXPECT_TRUE(model.markers()[2].p_BM.isApprox(Eigen::Vector3d(0, 0, -0.2))) << model.markers()[2].p_BM.transpose();
  EXPECT_TRUE(model.markers()[3].p_BM.isApprox(Eigen::Vector3d(0, 0, 0.0125))) << model.markers()[3].p_BM.transpose();
  // Without the list such a row stays an error, naming the way to estimate it.
  Model unchanged = TestModel();
  EXPECT_FALSE(LoadMarkerSet(path, &unchanged, &error));
  EXPECT_NE(error.find(":3: offset missing for marker 'B' (x, y, z empty; estimate it with wavefit markerset"),
            std::string::npos)
      << error;
  EXPECT_EQ(unchanged.num_markers(), 1);
}

// The lab sets load on the performer, and a Plug-in Gait capture under the CMU labels (the same
// landmarks) matches them through the alias map.
TEST(LoadMarkerSet, LabSetsLoadOnThePerformerAndMatchTheCmuCaptureThroughTheAliases) {
  const std::pair<const char*, int> sets[] = {{"performer_plugin_gait.csv", 39}, {"performer_helen_hayes.csv", 15}};
  for (const auto& [name, count] : sets) {
    Model model;
    std::string error;
    ASSERT_TRUE(kinematics::LoadUrdf(SourcePath("configs/models/performer.urdf"), kinematics::UrdfOptions(), &model,
                                     &error, nullptr))
        << error;
    ASSERT_TRUE(LoadMarkerSet(SourcePath(std::string("configs/markersets/") + name), &model, &error)) << error;
    EXPECT_EQ(model.num_markers(), count) << name;
    const std::string capture = testing::SharedDataPath("c3d/cmu/85_02.c3d");
    if (!testing::FileExists(capture)) continue;
    ObservationLoadOptions options;
    ASSERT_TRUE(io::ReadMarkerMap(SourcePath("configs/marker_maps/plugin_gait_aliases.csv"), &options.file_to_model,
                                  &error))
        << error;
    Observations observations;
    ObservationLoadReport report;
    ASSERT_TRUE(LoadObservations(capture, options, model, &observations, &report, &error)) << error;
    // The CMU captures have no single sacral marker (two PSIS markers instead).
    const std::vector<std::string> missing = count == 15 ? std::vector<std::string>{"SACR"} : std::vector<std::string>{};
    EXPECT_EQ(report.missing_markers, missing) << name;
  }
}

TEST(ApplyScalesFromFile, ListedLinkScalesItsSubtreeTimesTheUniformScale) {
  Model model = TestModel();
  std::string error;
  const std::string csv =
      WriteFile("scales.csv", "# per segment\nlink,scale\nthigh,1.1\nshank,0.9\n");
  ASSERT_TRUE(ApplyScalesFromFile(2.0, csv, &model, &error)) << error;
  auto scale_of = [&](const char* link) { return model.body_scales()[model.FindBody(link)]; };
  EXPECT_DOUBLE_EQ(scale_of("pelvis"), 2.0);
  EXPECT_DOUBLE_EQ(scale_of("torso"), 2.0);
  EXPECT_DOUBLE_EQ(scale_of("thigh"), 2.2);
  EXPECT_DOUBLE_EQ(scale_of("shank"), 1.8);
  ASSERT_TRUE(ApplyScalesFromFile(0.5, "", &model, &error)) << error;
  for (double s : model.body_scales()) EXPECT_EQ(s, 0.5);
}

TEST(ApplyScalesFromFile, ErrorsNameFileAndLine) {
  std::string error;
  {
    Model model = TestModel();
    EXPECT_FALSE(ApplyScalesFromFile(0.0, "", &model, &error));
    EXPECT_EQ(error, "scale must be positive, got 0");
  }
  struct Case {
    const char* name;
    const char* csv;
    const char* expected;
  };
  const Case cases[] = {
      {"missing_column.csv", "link,factor\nthigh,1\n", "missing column 'scale'"},
      {"unknown.csv", "link,scale\nthigh,1.1\nwing,2\n", ":3: unknown link 'wing'"},
      {"merged.csv", "link,scale\nsensor,1.1\n", ":2: link 'sensor' is merged into body 'thigh'"},
      {"duplicate.csv", "link,scale\nthigh,1.1\n# c\nthigh,1.2\n", ":4: duplicate link 'thigh'"},
      {"bad_number.csv", "link,scale\nthigh,big\n", ":2: bad number 'big'"},
      {"zero.csv", "link,scale\nthigh,0\n", ":2: scale must be positive"},
      {"missing_value.csv", "link,scale\nthigh\n", ":2: bad number ''"},
  };
  for (const Case& c : cases) {
    const std::string path = WriteFile(c.name, c.csv);
    Model model = TestModel();
    EXPECT_FALSE(ApplyScalesFromFile(1.5, path, &model, &error)) << c.name;
    EXPECT_EQ(error.rfind(path, 0), 0u) << error;
    EXPECT_NE(error.find(c.expected), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    for (double s : model.body_scales()) EXPECT_EQ(s, 1.0) << "model changed on error";
  }
  Model model = TestModel();
  EXPECT_FALSE(
      ApplyScalesFromFile(1.0, ::testing::TempDir() + "/absent_scales.csv", &model, &error));
  EXPECT_NE(error.find("absent_scales.csv"), std::string::npos) << error;
}

TEST(LoadModel, AppliesUrdfScalesAndMarkerSetInOrder) {
  ModelFiles files;
  files.urdf = WriteFile("r.urdf", kUrdf);
  files.scale = 1.5;
  files.link_scales = WriteFile("r_scales.csv", "link,scale\nshank,0.8\n");
  files.markerset =
      WriteFile("r_markers.csv", "marker,link,x,y,z\nK,shank,0,0,-0.1\nS,sensor,0.01,0,0\n");
  Model model;
  std::vector<std::string> warnings;
  std::string error;
  ASSERT_TRUE(LoadModel(files, &model, &warnings, &error)) << error;
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(model.source(), files.urdf);
  ASSERT_EQ(model.num_markers(), 2);
  // The same model step by step.
  Model expected;
  ASSERT_TRUE(kinematics::LoadUrdf(files.urdf, &expected, &error)) << error;
  ASSERT_TRUE(kinematics::ApplyScales(1.5, {{"shank", 0.8}}, &expected, &error)) << error;
  kinematics::MarkerSpec k, s;
  k.name = "K";
  k.link = "shank";
  k.p_LM = Eigen::Vector3d(0, 0, -0.1);
  s.name = "S";
  s.link = "sensor";
  s.p_LM = Eigen::Vector3d(0.01, 0, 0);
  ASSERT_TRUE(kinematics::AddMarkers({k, s}, &expected, &error)) << error;
  EXPECT_EQ(model.body_scales(), expected.body_scales());
  for (int j = 0; j < 2; ++j) EXPECT_EQ(model.markers()[j].p_BM, expected.markers()[j].p_BM);
  EXPECT_LT((model.markers()[0].p_BM - Eigen::Vector3d(0, 0, -0.12)).norm(), 1e-15);

  // Each step's error comes through; no marker set is fine.
  files.markerset.clear();
  ASSERT_TRUE(LoadModel(files, &model, nullptr, &error)) << error;
  EXPECT_EQ(model.num_markers(), 0);
  ModelFiles bad = files;
  bad.urdf.clear();
  EXPECT_FALSE(LoadModel(bad, &model, nullptr, &error));
  EXPECT_EQ(error, "urdf: no file given");
  bad = files;
  bad.urdf = ::testing::TempDir() + "/absent.urdf";
  EXPECT_FALSE(LoadModel(bad, &model, nullptr, &error));
  EXPECT_EQ(error.rfind(bad.urdf, 0), 0u) << error;
  bad = files;
  bad.scale = -2;
  EXPECT_FALSE(LoadModel(bad, &model, nullptr, &error));
  EXPECT_EQ(error, "scale must be positive, got -2");
  bad = files;
  bad.markerset = WriteFile("r_bad_markers.csv", "marker,link,x,y,z\nK,wing,0,0,0\n");
  EXPECT_FALSE(LoadModel(bad, &model, nullptr, &error));
  EXPECT_EQ(error, bad.markerset + ":2: unknown link 'wing' for marker 'K'");
}

TEST(LoadModel, ReportsIgnoredUrdfContentAsWarnings) {
  ModelFiles files;
  files.urdf = WriteFile("floating_root.urdf", R"(<robot name="f">
  <link name="world"/><link name="pelvis"/><link name="thigh"/>
  <joint name="root" type="floating"><parent link="world"/><child link="pelvis"/></joint>
  <joint name="hip" type="revolute"><parent link="pelvis"/><child link="thigh"/><origin xyz="0 0.1 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)");
  Model model;
  std::vector<std::string> warnings;
  std::string error;
  ASSERT_TRUE(LoadModel(files, &model, &warnings, &error)) << error;
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind(files.urdf, 0), 0u) << warnings[0];
  files.urdf_options.drop_floating_root_joint = false;
  EXPECT_FALSE(LoadModel(files, &model, &warnings, &error));
}

// Scaled (bodies and joint offsets) and re-offset performer -> model.urdf + markerset.csv ->
// LoadModel: the same marker positions at random poses, with every body scale 1.
TEST(WriteScaledUrdf, WrittenFilesReproduceTheCalibratedModel) {
  ModelFiles files;
  files.urdf = SourcePath("configs/models/performer.urdf");
  files.markerset = SourcePath("configs/markersets/performer_cmu41.csv");
  Model model;
  std::string error;
  ASSERT_TRUE(LoadModel(files, &model, nullptr, &error)) << error;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> scales(model.num_bodies());
  for (double& s : scales) s = 1 + 0.1 * u(rng);
  ASSERT_TRUE(kinematics::SetBodyScales(scales, &model, &error)) << error;
  std::vector<double> factors(model.num_joints());
  for (double& f : factors) f = 1 + 0.1 * u(rng);
  ASSERT_TRUE(kinematics::ScaleJointOffsets(factors, &model, &error)) << error;
  std::vector<Eigen::Vector3d> offsets;
  for (const kinematics::Marker& m : model.markers()) {
    offsets.push_back(m.p_BM + 0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  }
  ASSERT_TRUE(kinematics::SetMarkerOffsets(offsets, &model, &error)) << error;
  ModelFiles written;
  written.urdf = ::testing::TempDir() + "written.urdf";
  written.markerset = ::testing::TempDir() + "written.csv";
  ASSERT_TRUE(WriteScaledUrdf(model, written.urdf, &error)) << error;
  ASSERT_TRUE(WriteMarkerSet(model, {}, written.markerset, "a comment\non two lines", &error)) << error;
  Model loaded;
  ASSERT_TRUE(LoadModel(written, &loaded, nullptr, &error)) << error;
  ASSERT_EQ(loaded.num_markers(), model.num_markers());
  ASSERT_EQ(loaded.dof_names(), model.dof_names());
  for (double s : loaded.body_scales()) EXPECT_EQ(s, 1.0);
  std::vector<Eigen::Vector3d> expected, found;
  for (int state = 0; state < 5; ++state) {
    Eigen::VectorXd q(model.num_dofs());
    for (int i = 0; i < q.size(); ++i) q[i] = u(rng);
    kinematics::MarkerPositions(model, q, &expected);
    kinematics::MarkerPositions(loaded, q, &found);
    for (int j = 0; j < model.num_markers(); ++j) {
      EXPECT_LT((expected[j] - found[j]).norm(), 1e-7) << model.markers()[j].name;
    }
  }
}

TEST(WriteScaledUrdf, ModelWithoutSourceFileIsAnError) {
  Model model;
  std::string error;
  ASSERT_TRUE(kinematics::LoadUrdfString("<robot name='r'><link name='a'/></robot>",
                                         "",
                                         kinematics::UrdfOptions(),
                                         &model,
                                         &error,
                                         nullptr))
      << error;
  const std::string path = ::testing::TempDir() + "never.urdf";
  EXPECT_FALSE(WriteScaledUrdf(model, path, &error));
  EXPECT_NE(error.find("not loaded from a file"), std::string::npos) << error;
  EXPECT_FALSE(testing::FileExists(path));
  // A source file that has gone since loading.
  const std::string gone = WriteFile("gone.urdf", kUrdf);
  ASSERT_TRUE(kinematics::LoadUrdf(gone, &model, &error)) << error;
  std::remove(gone.c_str());
  EXPECT_FALSE(WriteScaledUrdf(model, path, &error));
  EXPECT_EQ(error.rfind(gone + ":", 0), 0u) << error;
  EXPECT_FALSE(testing::FileExists(path));
}

TEST(WriteMarkerSet, StiffnessRoundTripsAndAnUnwritablePathIsAnError) {
  Model model = TestModel();
  std::string error;
  const std::string in = WriteFile(
      "stiff_in.csv", "marker,link,x,y,z,stiffness\nA,pelvis,0.1,0,0,2.5\nB,thigh,0,0.05,-0.2,\n");
  std::map<std::string, double> stiffness;
  ASSERT_TRUE(LoadMarkerSet(in, &model, &error, nullptr, &stiffness)) << error;
  const std::string out = ::testing::TempDir() + "stiff_out.csv";
  ASSERT_TRUE(WriteMarkerSet(model, stiffness, out, "", &error)) << error;
  Model again;
  ASSERT_TRUE(kinematics::LoadUrdfString(
      kUrdf, "r.urdf", kinematics::UrdfOptions(), &again, &error, nullptr))
      << error;
  std::map<std::string, double> stiffness_again;
  ASSERT_TRUE(LoadMarkerSet(out, &again, &error, nullptr, &stiffness_again)) << error;
  ASSERT_EQ(again.num_markers(), 3);  // "existing" and B without a stiffness
  EXPECT_EQ(stiffness_again, (std::map<std::string, double>{{"A", 2.5}}));
  const std::string unwritable = ::testing::TempDir() + "/no_such_directory/markerset.csv";
  EXPECT_FALSE(WriteMarkerSet(model, stiffness, unwritable, "", &error));
  EXPECT_NE(error.find(unwritable), std::string::npos) << error;
  EXPECT_FALSE(testing::FileExists(unwritable));
}

}  // namespace
}  // namespace wavefit::core
