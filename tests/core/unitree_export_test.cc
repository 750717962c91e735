#include "core/export/unitree_export.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "kinematics/urdf_loader.h"

namespace wavefit::core {
namespace {

kinematics::Model TwoJoints() {
  const std::string xml = R"(<robot name="r">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="j_first" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="3" effort="1"/></joint>
  <joint name="j_second" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 -0.3"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" velocity="3" effort="1"/></joint>
</robot>)";
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdfString(xml, "two.urdf", kinematics::UrdfOptions(), &model, &error, nullptr))
      << error;
  return model;
}

TEST(UnitreeExport, KnownRotationGivesItsQuaternionXyzw) {
  // 90 deg about +Z: (x, y, z, w) = (0, 0, sin 45, cos 45).
  const Eigen::Vector4d q = QuaternionXyzwFromRotationVector(Eigen::Vector3d(0, 0, M_PI / 2));
  EXPECT_NEAR(q[0], 0, 1e-15);
  EXPECT_NEAR(q[1], 0, 1e-15);
  EXPECT_NEAR(q[2], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(q[3], std::sqrt(0.5), 1e-15);
  // Identity.
  EXPECT_EQ(QuaternionXyzwFromRotationVector(Eigen::Vector3d::Zero()), Eigen::Vector4d(0, 0, 0, 1));
}

TEST(UnitreeExport, QuaternionMatchesTheRotationMatrixAtRandomRotations) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d r(u(rng), u(rng), u(rng) * 0.5);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
    const Eigen::Vector4d xyzw = QuaternionXyzwFromRotationVector(r);
    EXPECT_NEAR(xyzw.norm(), 1, 1e-14);
    const Eigen::Quaterniond quaternion(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);  // Eigen's (w, x, y, z)
    EXPECT_LT((quaternion.toRotationMatrix() - R).norm(), 1e-12);
    if (r.norm() < M_PI) {
      EXPECT_LT((RotationVectorFromQuaternionXyzw(xyzw) - r).norm(), 1e-12);
    }
  }
}

TEST(UnitreeExport, RowLayoutIsRootXyzQuaternionXyzwThenJointsInDofOrder) {
  const kinematics::Model model = TwoJoints();
  ASSERT_EQ(model.num_dofs(), 8);
  ASSERT_EQ(model.dof_names()[6], "j_first");
  Eigen::MatrixXd q(2, 8);
  // base_rx, base_ry, base_rz, base_x, base_y, base_z, j_first, j_second
  q << 0, 0, M_PI / 2, 1.5, -2.25, 0.75, 0.125, -0.5,
       0.3, -0.2, 0.1, 0, 0, 1, 0, 1;
  const std::string path = ::testing::TempDir() + "unitree_export_test.csv";
  std::string error;
  ASSERT_TRUE(WriteUnitreeCsv(path, model, q, &error)) << error;
  Eigen::MatrixXd rows;
  ASSERT_TRUE(ReadUnitreeCsv(path, &rows, &error)) << error;
  ASSERT_EQ(rows.rows(), 2);
  ASSERT_EQ(rows.cols(), 7 + 2);
  EXPECT_DOUBLE_EQ(rows(0, 0), 1.5);
  EXPECT_DOUBLE_EQ(rows(0, 1), -2.25);
  EXPECT_DOUBLE_EQ(rows(0, 2), 0.75);
  EXPECT_NEAR(rows(0, 3), 0, 1e-9);
  EXPECT_NEAR(rows(0, 4), 0, 1e-9);
  EXPECT_NEAR(rows(0, 5), std::sqrt(0.5), 1e-8);
  EXPECT_NEAR(rows(0, 6), std::sqrt(0.5), 1e-8);
  EXPECT_DOUBLE_EQ(rows(0, 7), 0.125);
  EXPECT_DOUBLE_EQ(rows(0, 8), -0.5);
  // Read back: the quaternion gives the rotation vector that was written.
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d r = RotationVectorFromQuaternionXyzw(rows.row(k).segment<4>(3).transpose());
    EXPECT_LT((r - q.row(k).head<3>().transpose()).norm(), 1e-8) << k;
    EXPECT_NEAR(rows(k, 8), q(k, 7), 1e-9);
  }
}

TEST(UnitreeExport, ReadRejectsRaggedRows) {
  const std::string path = ::testing::TempDir() + "unitree_ragged.csv";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("1,2,3\n1,2\n", f);
    std::fclose(f);
  }
  Eigen::MatrixXd rows;
  std::string error;
  EXPECT_FALSE(ReadUnitreeCsv(path, &rows, &error));
  EXPECT_NE(error.find(":2:"), std::string::npos) << error;
}

}  // namespace
}  // namespace wavefit::core
