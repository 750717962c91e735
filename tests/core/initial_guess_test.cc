#include "core/initial_guess.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace wavefit::core {
namespace {

TEST(RigidFit, RecoversAKnownTransform) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d d(0.3, -1.2, 0.9);
  std::vector<Eigen::Vector3d> a, b;
  for (int i = 0; i < 5; ++i) {
    a.emplace_back(u(rng), u(rng), u(rng));
    b.push_back(R * a.back() + d);
  }
  Eigen::Matrix3d R_fit;
  Eigen::Vector3d d_fit;
  RigidFit(a, b, &R_fit, &d_fit);
  EXPECT_LT((R_fit - R).norm(), 1e-12);
  EXPECT_LT((d_fit - d).norm(), 1e-12);
  // Three points that form a mirror image still give a rotation.
  EXPECT_NEAR(R_fit.determinant(), 1.0, 1e-12);
}

TEST(UnwrappedRotationVector, StaysContinuousThroughPi) {
  // A steady spin about z through several turns: the unwrapped vectors grow without jumps.
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (int i = 1; i <= 400; ++i) {
    const double angle = 0.02 * i;  // up to 8 rad > 2 pi
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d r = UnwrappedRotationVector(R, previous);
    EXPECT_NEAR(r.z(), angle, 1e-9) << i;
    EXPECT_LT((r - previous).norm(), 0.03) << i;
    previous = r;
  }
}

TEST(UnwrappedRotationVector, IsTheLogNearTheReference) {
  const Eigen::Vector3d r(0.3, -0.2, 0.1);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  EXPECT_LT((UnwrappedRotationVector(R, Eigen::Vector3d::Zero()) - r).norm(), 1e-12);
  EXPECT_LT(UnwrappedRotationVector(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()).norm(), 1e-15);
}

}  // namespace
}  // namespace wavefit::core
