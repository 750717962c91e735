#include "kinematics/so3.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace wavefit::kinematics {
namespace {

Eigen::Vector3d RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(*rng), n(*rng), n(*rng));
  return v.normalized();
}

TEST(So3, ExpMatchesAngleAxisAndIsARotation) {
  std::mt19937 rng(1);
  for (double angle :
       {0.0, 1e-12, 1e-9, 1e-5, 1e-4, 2e-4, 0.04, 0.06, 0.5, 1.0, 3.0, 3.1, M_PI, 4.0}) {
    const Eigen::Vector3d u = RandomUnit(&rng);
    const Eigen::Matrix3d R = ExpSO3(angle * u);
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(angle, u).toRotationMatrix();
    EXPECT_LT((R - expected).norm(), 1e-15 * 10) << "angle " << angle;
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

TEST(So3, LogInvertsExpIncludingNearPi) {
  std::mt19937 rng(2);
  for (double angle : {0.0,
                       1e-12,
                       1e-9,
                       1e-6,
                       1e-3,
                       0.5,
                       1.5,
                       1.5707,
                       1.5709,
                       2.5,
                       3.0,
                       3.1,
                       M_PI - 1e-3,
                       M_PI - 1e-5,
                       M_PI - 1e-7}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Vector3d r = angle * RandomUnit(&rng);
      const Eigen::Vector3d back = LogSO3(ExpSO3(r));
      EXPECT_LT((back - r).norm(), angle > 3.14 ? 1e-8 : 1e-12)
          << "angle " << angle << " r " << r.transpose() << " back " << back.transpose();
      // Whatever the branch, Exp(Log(R)) == R.
      EXPECT_LT((ExpSO3(back) - ExpSO3(r)).norm(), 1e-13);
    }
  }
  // Exactly pi: either sign of the axis is right.
  const Eigen::Vector3d r = M_PI * Eigen::Vector3d(1, 2, -2).normalized();
  EXPECT_LT((ExpSO3(LogSO3(ExpSO3(r))) - ExpSO3(r)).norm(), 1e-12);
  EXPECT_NEAR(LogSO3(ExpSO3(r)).norm(), M_PI, 1e-12);
}

// Exp(r + h e_i) = Exp(r) Exp(J_r(r) h e_i) + O(h^2): column i of J_r is Log(Exp(r)^T Exp(r + h
// e_i)) / h, central differences.
TEST(So3, RightJacobianMatchesNumericDiff) {
  std::mt19937 rng(3);
  const double h = 1e-6;
  for (double angle : {0.0, 1e-9, 1e-5, 0.01, 0.049, 0.051, 0.3, 1.0, 2.0, 3.1}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Vector3d r = angle * RandomUnit(&rng);
      const Eigen::Matrix3d J = RightJacobianSO3(r);
      Eigen::Matrix3d J_numeric;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(i);
        const Eigen::Matrix3d Rt = ExpSO3(r).transpose();
        J_numeric.col(i) = (LogSO3(Rt * ExpSO3(r + e)) - LogSO3(Rt * ExpSO3(r - e))) / (2 * h);
      }
      EXPECT_LT((J - J_numeric).norm(), 1e-8) << "angle " << angle;
    }
  }
}

TEST(So3, RightJacobianSeriesIsContinuousAtItsThreshold) {
  const Eigen::Vector3d u = Eigen::Vector3d(0.3, -0.4, 0.5).normalized();
  const Eigen::Matrix3d below = RightJacobianSO3((0.05 - 1e-12) * u);
  const Eigen::Matrix3d above = RightJacobianSO3((0.05 + 1e-12) * u);
  EXPECT_LT((below - above).norm(), 1e-11);
  EXPECT_LT((RightJacobianSO3(Eigen::Vector3d::Zero()) - Eigen::Matrix3d::Identity()).norm(),
            0.0 + 1e-300);
}

TEST(So3, HatIsTheCrossProduct) {
  const Eigen::Vector3d a(1, -2, 3), b(-0.5, 4, 2);
  EXPECT_LT((Hat(a) * b - a.cross(b)).norm(), 1e-15);
}

}  // namespace
}  // namespace wavefit::kinematics
