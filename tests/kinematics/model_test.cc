#include "kinematics/model.h"

#include <gtest/gtest.h>

#include <set>

#include "kinematics/urdf_loader.h"
#include "tests/test_paths.h"

namespace wavefit::kinematics {
namespace {

using wavefit::testing::FileExists;
using wavefit::testing::SharedDataPath;
using wavefit::testing::SourcePath;

std::vector<std::string> ModelPaths() {
  std::vector<std::string> paths;
  for (const char* robot : {"urdf/unitree_g1/g1_29dof.urdf",
                            "urdf/unitree_h1/h1.urdf",
                            "urdf/pal_talos/talos_reduced.urdf",
                            "urdf/bd_atlas/atlas_minimal_contact.urdf"}) {
    if (FileExists(SharedDataPath(robot))) paths.push_back(SharedDataPath(robot));
  }
  if (FileExists(SourcePath("configs/models/performer.urdf"))) {
    paths.push_back(SourcePath("configs/models/performer.urdf"));
  }
  return paths;
}

// The chains partition the DOFs, the base comes first, each chain is sorted and unbranched
// (each joint after the first is the only child joint of the previous joint's body), and each
// chain is maximal (its first joint's parent is the root or a branching body).
TEST(Model, DofChainsPartitionTheDofsIntoMaximalUnbranchedRuns) {
  const std::vector<std::string> paths = ModelPaths();
  if (paths.empty()) GTEST_SKIP() << "shared data not found (../shared/data beside the checkout)";
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    Model model;
    std::string error;
    ASSERT_TRUE(LoadUrdf(path, &model, &error)) << error;
    const auto& chains = model.dof_chains();
    ASSERT_FALSE(chains.empty());
    EXPECT_EQ(chains[0], (std::vector<int>{0, 1, 2, 3, 4, 5}));
    std::vector<int> seen(model.num_dofs(), 0);
    for (const auto& chain : chains) {
      ASSERT_FALSE(chain.empty());
      EXPECT_TRUE(std::is_sorted(chain.begin(), chain.end()));
      for (int dof : chain) ++seen[dof];
    }
    for (int d = 0; d < model.num_dofs(); ++d) EXPECT_EQ(seen[d], 1) << model.dof_names()[d];
    for (size_t c = 1; c < chains.size(); ++c) {
      const Joint& first = model.joint(chains[c][0] - 6);
      const Body& start = model.body(first.parent_body);
      EXPECT_TRUE(first.parent_body == 0 || start.child_joints.size() > 1) << first.name;
      for (size_t i = 1; i < chains[c].size(); ++i) {
        const Joint& joint = model.joint(chains[c][i] - 6);
        const Joint& previous = model.joint(chains[c][i - 1] - 6);
        EXPECT_EQ(joint.parent_body, previous.child_body) << joint.name;
        EXPECT_EQ(model.body(joint.parent_body).child_joints.size(), 1u) << joint.name;
      }
    }
  }
}

TEST(Model, G1ChainsAreLegsWaistAndArms) {
  const std::string path = SharedDataPath("urdf/unitree_g1/g1_29dof.urdf");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdf(path, &model, &error)) << error;
  std::vector<size_t> sizes;
  for (const auto& chain : model.dof_chains()) sizes.push_back(chain.size());
  EXPECT_EQ(sizes, (std::vector<size_t>{6, 6, 6, 3, 7, 7}));
  EXPECT_EQ(model.tree_depth(), 10);
}

TEST(Model, BodiesAreInDepthFirstOrderAndMarkerDofsFollowThePath) {
  const std::vector<std::string> paths = ModelPaths();
  if (paths.empty()) GTEST_SKIP() << "shared data not found (../shared/data beside the checkout)";
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    Model model;
    std::string error;
    ASSERT_TRUE(LoadUrdf(path, &model, &error)) << error;
    EXPECT_EQ(model.body(0).parent, -1);
    EXPECT_EQ(model.body(0).joint, -1);
    for (int j = 0; j < model.num_joints(); ++j) {
      const Joint& joint = model.joint(j);
      EXPECT_EQ(joint.dof, 6 + j);
      EXPECT_EQ(joint.child_body, j + 1);
      EXPECT_LT(joint.parent_body, joint.child_body);
      EXPECT_EQ(model.body(joint.child_body).joint, j);
      EXPECT_EQ(model.dof_names()[joint.dof], joint.name);
      EXPECT_EQ(model.FindBody(model.body(joint.child_body).name), joint.child_body);
    }
    // Depth-first: a body's subtree is a contiguous range right after it.
    for (int b = 1; b < model.num_bodies(); ++b) {
      const int parent = model.body(b).parent;
      for (int c = parent + 1; c < b; ++c) {
        // Every body between a parent and its child descends from that parent.
        int a = c;
        while (a > parent) a = model.body(a).parent;
        EXPECT_EQ(a, parent) << model.body(b).name;
      }
    }
    for (int b = 0; b < model.num_bodies(); ++b) {
      ASSERT_TRUE(AddMarker("m" + std::to_string(b),
                            model.body(b).name,
                            Eigen::Vector3d(0.1, 0, 0),
                            1,
                            &model,
                            &error));
      std::vector<int> expected;
      for (int c = b; c > 0; c = model.body(c).parent) expected.push_back(model.body(c).joint + 6);
      for (int d = 0; d < 6; ++d) expected.push_back(d);
      std::sort(expected.begin(), expected.end());
      EXPECT_EQ(model.marker_dofs(model.num_markers() - 1), expected);
    }
  }
}

TEST(Model, BaseDofsHaveNoLimitsAndNamesAreFixed) {
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString("<robot name=\"one\"><link name=\"only\"/></robot>",
                             "one.urdf",
                             UrdfOptions(),
                             &model,
                             &error,
                             nullptr))
      << error;
  EXPECT_EQ(model.num_dofs(), 6);
  EXPECT_EQ(model.num_bodies(), 1);
  EXPECT_EQ(
      model.dof_names(),
      (std::vector<std::string>{"base_rx", "base_ry", "base_rz", "base_x", "base_y", "base_z"}));
  for (int d = 0; d < 6; ++d) {
    EXPECT_FALSE(model.dof_limits(d).has_position);
    EXPECT_FALSE(model.dof_limits(d).has_velocity);
  }
  EXPECT_EQ(model.dof_chains().size(), 1u);
  EXPECT_FALSE(model.has_mass());
  EXPECT_EQ(model.tree_depth(), 0);
  EXPECT_STREQ(JointTypeName(JointType::kPrismatic), "prismatic");
}

}  // namespace
}  // namespace wavefit::kinematics
