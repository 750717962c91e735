#include "core/analysis/limits_report.h"

#include <gtest/gtest.h>

#include "kinematics/urdf_loader.h"

namespace wavefit::core {
namespace {

kinematics::Model TwoJoints() {
  const std::string xml = R"(<robot name="r">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="knee" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="2" velocity="3" effort="1"/></joint>
  <joint name="spin" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0 0 -0.3"/><axis xyz="0 0 1"/></joint>
</robot>)";
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdfString(xml, "two.urdf", kinematics::UrdfOptions(), &model, &error, nullptr))
      << error;
  return model;
}

TEST(LimitsReport, CountsViolationsOnAConstructedTrajectory) {
  const kinematics::Model model = TwoJoints();
  ASSERT_EQ(model.num_dofs(), 8);
  // knee samples: 3 below -0.1 (worst 0.4 below), 2 above 2 (worst 0.25), the rest inside;
  // limits themselves are not violations.
  const std::vector<double> knee = {-0.5, -0.2, -0.11, -0.1, 0.0, 1.0, 2.0, 2.25, 2.1, 1.0};
  const std::vector<double> knee_velocity = {0, 1, -3.5, 2, 3, -3, 4, 0, 0, 0};
  const int n = static_cast<int>(knee.size());
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(n, 8), qd = q, qdd = q;
  for (int k = 0; k < n; ++k) {
    q(k, 6) = knee[k];
    qd(k, 6) = knee_velocity[k];
    qdd(k, 6) = k == 4 ? -40 : 1;
    q(k, 7) = 100.0 * k;  // continuous: no limits, never a violation
    q(k, 3) = 50;         // base: not reported
  }
  const LimitsReport report = ComputeLimitsReport(model, q, qd, qdd);
  ASSERT_EQ(report.joints.size(), 2u);
  const JointLimitStats& stats = report.joints[0];
  EXPECT_EQ(stats.name, "knee");
  EXPECT_TRUE(stats.has_position_limits);
  EXPECT_DOUBLE_EQ(stats.lower, -0.1);
  EXPECT_DOUBLE_EQ(stats.upper, 2.0);
  EXPECT_DOUBLE_EQ(stats.min_position, -0.5);
  EXPECT_DOUBLE_EQ(stats.max_position, 2.25);
  EXPECT_DOUBLE_EQ(stats.max_abs_velocity, 4.0);
  EXPECT_DOUBLE_EQ(stats.max_abs_acceleration, 40.0);
  EXPECT_EQ(stats.position_violations, 5);
  EXPECT_NEAR(stats.worst_position_violation, 0.4, 1e-12);
  EXPECT_TRUE(stats.has_velocity_limit);
  EXPECT_DOUBLE_EQ(stats.velocity_limit, 3.0);
  EXPECT_EQ(stats.velocity_violations, 2);
  EXPECT_NEAR(stats.worst_velocity_violation, 1.0, 1e-12);

  EXPECT_EQ(report.joints[1].name, "spin");
  EXPECT_FALSE(report.joints[1].has_position_limits);
  EXPECT_EQ(report.joints[1].position_violations, 0);
  EXPECT_DOUBLE_EQ(report.joints[1].max_position, 900.0);

  EXPECT_EQ(report.position_violations, 5);
  EXPECT_NEAR(report.worst_position_violation, 0.4, 1e-12);
  EXPECT_EQ(report.worst_joint, "knee");
  EXPECT_EQ(report.velocity_violations, 2);
}

TEST(LimitsReport, InsideTrajectoryHasNoViolations) {
  const kinematics::Model model = TwoJoints();
  Eigen::MatrixXd q = Eigen::MatrixXd::Constant(5, 8, 0.5);
  const LimitsReport report = ComputeLimitsReport(model, q, 0 * q, 0 * q);
  EXPECT_EQ(report.position_violations, 0);
  EXPECT_EQ(report.worst_position_violation, 0.0);
  EXPECT_EQ(report.worst_joint, "");
}

}  // namespace
}  // namespace wavefit::core
