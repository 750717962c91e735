#include "kinematics/marker_set.h"

#include <gtest/gtest.h>

#include <cmath>

#include "kinematics/scaling.h"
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

MarkerSpec Spec(const std::string& name,
                const std::string& link,
                const Eigen::Vector3d& p_LM,
                double weight = 1.0) {
  MarkerSpec spec;
  spec.name = name;
  spec.link = link;
  spec.p_LM = p_LM;
  spec.weight = weight;
  return spec;
}

TEST(AddMarkers, AddsMarkersWithWeightAndMergedLinks) {
  Model model = TestModel();
  std::string error;
  ASSERT_TRUE(AddMarkers({Spec("LASI", "pelvis", Eigen::Vector3d(0.1, 0.12, 0.0), 2.0),
                          Spec("LTHI", "thigh", Eigen::Vector3d(0.0, 0.08, -0.2)),
                          Spec("SENS", "sensor", Eigen::Vector3d(0.01, 0, 0), 0.5)},
                         &model,
                         &error))
      << error;
  ASSERT_EQ(model.num_markers(), 3);
  EXPECT_EQ(model.FindMarker("LASI"), 0);
  EXPECT_EQ(model.FindMarker("nope"), -1);
  EXPECT_EQ(model.markers()[0].weight, 2.0);
  EXPECT_EQ(model.markers()[1].weight, 1.0);
  EXPECT_EQ(model.markers()[1].body, model.FindBody("thigh"));
  EXPECT_LT((model.markers()[1].p_BM - Eigen::Vector3d(0, 0.08, -0.2)).norm(), 1e-15);
  // On the merged sensor link: rotated by pi about z and offset by (0, 0, -0.2) in the thigh.
  EXPECT_EQ(model.markers()[2].body, model.FindBody("thigh"));
  EXPECT_LT((model.markers()[2].p_BM - Eigen::Vector3d(-0.01, 0, -0.2)).norm(), 1e-15);
  const std::vector<int> hip_dofs = {0, 1, 2, 3, 4, 5, 6};
  EXPECT_EQ(model.marker_dofs(1), hip_dofs);
  EXPECT_EQ(model.marker_dofs(0).size(), 6u);
  // Appended after the markers already there.
  ASSERT_TRUE(AddMarkers({Spec("LKNE", "thigh", Eigen::Vector3d(0, 0, -0.4))}, &model, &error))
      << error;
  EXPECT_EQ(model.FindMarker("LKNE"), 3);
}

TEST(AddMarkers, ErrorsNameTheMarkerAndLeaveTheModelUnchanged) {
  struct Case {
    const char* name;
    MarkerSpec bad;
    const char* expected;
  };
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const Case cases[] = {
      {"unknown link", Spec("B", "shin", zero), "unknown link 'shin' for marker 'B'"},
      {"duplicate in the list", Spec("A", "thigh", zero), "duplicate marker 'A'"},
      {"duplicate of the model's", Spec("existing", "thigh", zero), "duplicate marker 'existing'"},
      {"empty name", Spec("", "thigh", zero), "empty marker name"},
      {"non-finite offset",
       Spec("B", "thigh", Eigen::Vector3d(0, NAN, 0)),
       "marker 'B' has a non-finite offset"},
      {"negative weight",
       Spec("B", "thigh", zero, -1.0),
       "marker 'B' has a negative or non-finite weight"},
      {"infinite weight",
       Spec("B", "thigh", zero, INFINITY),
       "marker 'B' has a negative or non-finite weight"},
  };
  for (const Case& c : cases) {
    Model model = TestModel();
    std::string error;
    ASSERT_TRUE(AddMarker("existing", "pelvis", Eigen::Vector3d::Zero(), 1.0, &model, &error))
        << error;
    int failed = -7;
    EXPECT_FALSE(AddMarkers(
        {Spec("A", "pelvis", zero), c.bad, Spec("C", "thigh", zero)}, &model, &error, &failed))
        << c.name;
    EXPECT_EQ(error, c.expected) << c.name;
    EXPECT_EQ(failed, 1) << c.name;
    EXPECT_EQ(model.num_markers(), 1) << c.name << ": model changed on error";
  }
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

// pelvis -> hip (at 0.1 left) -> thigh -> knee (0.4 below) -> shank (a leaf); thigh and shank
// with inertials, the thigh's merged sensor link too (rotated by pi about z).
const char kBoneUrdf[] = R"(<robot name="b">
  <link name="pelvis"/>
  <link name="hip_1"/>
  <link name="thigh"><inertial><origin xyz="0 0 -0.2"/><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="sensor"><inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="shank"/>
  <joint name="hip_a" type="revolute"><parent link="pelvis"/><child link="hip_1"/><origin xyz="0 0.1 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="hip_b" type="revolute"><parent link="hip_1"/><child link="thigh"/><origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="mount" type="fixed"><parent link="thigh"/><child link="sensor"/><origin xyz="0 0 -0.2" rpy="0 0 3.141592653589793"/></joint>
  <joint name="knee" type="revolute"><parent link="thigh"/><child link="shank"/><origin xyz="0 0 -0.4"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="2" effort="1" velocity="1"/></joint>
</robot>)";

TEST(BodyBone, RunsToTheNearestJointElsewhereOrBeyondALeaf) {
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString(kBoneUrdf, "b.urdf", UrdfOptions(), &model, &error, nullptr)) << error;
  const int pelvis = model.FindBody("pelvis"), hip = model.FindBody("hip_1"), thigh = model.FindBody("thigh"),
            shank = model.FindBody("shank");
  EXPECT_TRUE(BodyBone(model, pelvis).end.isApprox(Eigen::Vector3d(0, 0.1, 0)));
  // hip_1 shares its origin with the thigh: its bone runs on to the knee.
  EXPECT_TRUE(BodyBone(model, hip).end.isApprox(Eigen::Vector3d(0, 0, -0.4)));
  EXPECT_FALSE(BodyBone(model, thigh).leaf);
  EXPECT_TRUE(BodyBone(model, thigh).end.isApprox(Eigen::Vector3d(0, 0, -0.4)));
  const Bone leaf = BodyBone(model, shank);
  EXPECT_TRUE(leaf.leaf);
  EXPECT_TRUE(leaf.end.isApprox(Eigen::Vector3d(0, 0, -0.1))) << leaf.end.transpose();
  EXPECT_NEAR(DistanceFromBone(model, thigh, Eigen::Vector3d(0.05, 0, -0.2)), 0.05, 1e-12);
  EXPECT_NEAR(DistanceFromBone(model, thigh, Eigen::Vector3d(0, 0, 0.03)), 0.03, 1e-12);  // past the end
}

TEST(SegmentCentres, CentreOfMassOfTheMergedLinksElseTheBoneMidpoint) {
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString(kBoneUrdf, "b.urdf", UrdfOptions(), &model, &error, nullptr)) << error;
  std::vector<Eigen::Vector3d> centres = SegmentCentres(model, kBoneUrdf);
  ASSERT_EQ(static_cast<int>(centres.size()), model.num_bodies());
  // Thigh (0, 0, -0.2) and sensor at (-0.1, 0, -0.2) in the thigh frame, equal masses.
  EXPECT_TRUE(centres[model.FindBody("thigh")].isApprox(Eigen::Vector3d(-0.05, 0, -0.2)))
      << centres[model.FindBody("thigh")].transpose();
  EXPECT_TRUE(centres[model.FindBody("shank")].isApprox(Eigen::Vector3d(0, 0, -0.05)));
  EXPECT_TRUE(centres[model.FindBody("pelvis")].isApprox(Eigen::Vector3d(0, 0.05, 0)));
  // The body scales apply to the inertial origins as to the geometry.
  ASSERT_TRUE(ApplyScales(2.0, {}, &model, &error)) << error;
  centres = SegmentCentres(model, kBoneUrdf);
  EXPECT_TRUE(centres[model.FindBody("thigh")].isApprox(Eigen::Vector3d(-0.1, 0, -0.4)));
  // Without (or with unreadable) URDF text, bone midpoints only.
  centres = SegmentCentres(model, "not xml");
  EXPECT_TRUE(centres[model.FindBody("thigh")].isApprox(Eigen::Vector3d(0, 0, -0.4)));
}

}  // namespace
}  // namespace wavefit::kinematics
