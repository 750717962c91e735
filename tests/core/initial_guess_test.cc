#include "core/fit/initial_guess.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/fit/model_files.h"
#include "core/synth/synth.h"
#include "kinematics/urdf_loader.h"
#include "tests/core/fit_test_support.h"
#include "tests/test_paths.h"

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

Eigen::Matrix3d Exp(const Eigen::Vector3d& r) {
  return r.norm() < 1e-15 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
}

// The windowed fit starts each window's base on the previous window's branch of the rotation
// vector (|r| may exceed pi after turns): the same rotations, unwrapped from the reference.
TEST(InitialBasePoses, StartsOnTheBranchOfTheReference) {
  kinematics::Model model;
  std::string error;
  ASSERT_TRUE(kinematics::LoadUrdf(testing::SourcePath("configs/models/performer.urdf"), &model, &error)) << error;
  ASSERT_TRUE(core::LoadMarkerSet(testing::SourcePath("configs/markersets/performer_cmu41.csv"), &model, &error))
      << error;
  SynthOptions synth;
  synth.duration_s = 1;
  synth.rate_hz = 20;
  SynthCapture capture;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = testing::ObservationsOf(model, capture.markers);
  const Eigen::MatrixXd plain = InitialBasePoses(model, observations);
  const Eigen::Vector3d r0 = plain.row(0).head<3>().transpose();
  ASSERT_GT(r0.norm(), 1e-3);
  ASSERT_LT(r0.norm(), M_PI);
  const Eigen::Vector3d reference = r0 * (1 + 2 * M_PI / r0.norm());  // the same rotation, one turn on
  const Eigen::MatrixXd unwrapped = InitialBasePoses(model, observations, reference);
  EXPECT_LT((unwrapped.row(0).head<3>().transpose() - reference).norm(), 1e-9);
  for (int k = 0; k < observations.num_frames(); ++k) {
    const Eigen::Vector3d a = plain.row(k).head<3>().transpose(), b = unwrapped.row(k).head<3>().transpose();
    EXPECT_LT((Exp(a) - Exp(b)).norm(), 1e-9) << k;
    EXPECT_GT(b.norm(), M_PI) << k;
    EXPECT_LT((unwrapped.row(k).tail<3>() - plain.row(k).tail<3>()).norm(), 1e-12) << k;
  }
}

}  // namespace
}  // namespace wavefit::core
