#include "core/export/limit_mapping.h"

#include <gtest/gtest.h>

#include <random>

#include "kinematics/urdf_loader.h"

namespace wavefit::core {
namespace {

// Three revolute joints with limits [-1, 0.5], [0, 2], [-0.2, 0.2] and one continuous joint.
kinematics::Model ThreeJoints() {
  const std::string xml = R"(<robot name="r">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <joint name="j0" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.5" velocity="5" effort="1"/></joint>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="2" velocity="5" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0 -0.3"/><axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" velocity="5" effort="1"/></joint>
  <joint name="j3" type="continuous"><parent link="c"/><child link="d"/><axis xyz="0 0 1"/></joint>
</robot>)";
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdfString(xml, "three.urdf", kinematics::UrdfOptions(), &model, &error, nullptr))
      << error;
  return model;
}

TEST(LimitMapping, ParsesNames) {
  LimitMapping mapping;
  EXPECT_TRUE(ParseLimitMapping("scale", &mapping));
  EXPECT_EQ(mapping, LimitMapping::kScale);
  EXPECT_TRUE(ParseLimitMapping("none", &mapping));
  EXPECT_EQ(mapping, LimitMapping::kNone);
  EXPECT_FALSE(ParseLimitMapping("clamp", &mapping));
}

TEST(LimitMapping, ScaledTrajectoryLandsExactlyInsideTheRange) {
  const kinematics::Model model = ThreeJoints();
  ASSERT_EQ(model.num_dofs(), 10);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 1);
  const int n = 200;
  Eigen::MatrixXd q(n, model.num_dofs());
  for (int k = 0; k < n; ++k) {
    const double t = k / (n - 1.0);
    q.row(k).setZero();
    q(k, 0) = 3 * t;                          // base: never mapped
    q(k, 6) = -1.7 + 3.0 * std::sin(7 * t);   // j0: wider than its range -> scaled
    q(k, 7) = 1.5 + 0.8 * t;                  // j1: narrower, above -> translated
    q(k, 8) = 0.1 * std::cos(3 * t);          // j2: inside -> left alone
    q(k, 9) = 10 * t + 0.01 * noise(rng);     // j3: no limits -> left alone
  }
  const std::vector<DofAffineMap> maps = ComputeLimitMapping(model, q);
  ASSERT_EQ(maps.size(), 10u);
  EXPECT_FALSE(maps[0].mapped());
  EXPECT_TRUE(maps[6].mapped());
  EXPECT_NE(maps[6].scale, 1.0);
  EXPECT_EQ(maps[7].scale, 1.0);
  EXPECT_NEAR(maps[7].offset, 2.0 - 2.3, 1e-12);
  EXPECT_FALSE(maps[8].mapped());
  EXPECT_FALSE(maps[9].mapped());

  Eigen::MatrixXd mapped = q;
  ApplyLimitMapping(model, maps, 0, &mapped);
  // Scaled joint: its extremes land on the limits, everything inside.
  EXPECT_DOUBLE_EQ(mapped.col(6).minCoeff(), -1.0);
  EXPECT_DOUBLE_EQ(mapped.col(6).maxCoeff(), 0.5);
  EXPECT_DOUBLE_EQ(mapped.col(7).maxCoeff(), 2.0);
  EXPECT_GE(mapped.col(7).minCoeff(), 0.0);
  for (int dof = 6; dof <= 8; ++dof) {
    const auto& limits = model.dof_limits(dof);
    for (int k = 0; k < n; ++k) {
      EXPECT_GE(mapped(k, dof), limits.lower);
      EXPECT_LE(mapped(k, dof), limits.upper);
    }
  }
  // Affine: the shape is kept (order of samples preserved), untouched DOFs identical.
  EXPECT_EQ(mapped.col(8), q.col(8));
  EXPECT_EQ(mapped.col(9), q.col(9));
  EXPECT_EQ(mapped.col(0), q.col(0));
  for (int k = 1; k < n; ++k) {
    EXPECT_EQ(mapped(k, 6) > mapped(k - 1, 6), q(k, 6) > q(k - 1, 6)) << k;
  }

  // Derivatives get the scale only.
  Eigen::MatrixXd velocity = Eigen::MatrixXd::Ones(3, model.num_dofs());
  ApplyLimitMapping(model, maps, 1, &velocity);
  EXPECT_DOUBLE_EQ(velocity(0, 6), maps[6].scale);
  EXPECT_DOUBLE_EQ(velocity(0, 7), 1.0);
  EXPECT_DOUBLE_EQ(velocity(0, 0), 1.0);
}

TEST(LimitMapping, EmptyTrajectoryGivesIdentity) {
  const kinematics::Model model = ThreeJoints();
  for (const DofAffineMap& map : ComputeLimitMapping(model, Eigen::MatrixXd(0, model.num_dofs()))) {
    EXPECT_FALSE(map.mapped());
  }
}

}  // namespace
}  // namespace wavefit::core
