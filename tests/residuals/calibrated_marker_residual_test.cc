#include "residuals/calibrated_marker_residual.h"

#include <gtest/gtest.h>

#include <random>

#include "kinematics/forward_kinematics.h"
#include "kinematics/scaling.h"
#include "tests/residuals/test_model.h"

namespace wavefit::residuals {
namespace {

// Groups of the test tree's joint offsets: shoulder and wrist share group 0, elbow is group 1,
// slide is in none.
std::vector<int> TestGroups(const kinematics::Model& model) {
  std::vector<int> group(model.num_joints(), -1);
  group[model.FindJoint("shoulder")] = 0;
  group[model.FindJoint("wrist")] = 0;
  group[model.FindJoint("elbow")] = 1;
  return group;
}

Eigen::VectorXd RandomQ(const kinematics::Model& model, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q(model.num_dofs());
  for (int i = 0; i < q.size(); ++i) q[i] = u(*rng);
  q.segment<3>(3) *= 2;
  q[6 + model.FindJoint("slide")] *= 0.1;  // metres
  return q;
}

TEST(CalibratedMarkerResidual, MatchesForwardKinematicsOfTheScaledModel) {
  kinematics::Model model;
  std::string error;
  ASSERT_TRUE(testing::MakeTestModel(&model, &error)) << error;
  const std::vector<int> group = TestGroups(model);
  std::mt19937 rng(8);
  const double s[2] = {1.13, 0.91};
  // The same factors applied to the model's joint offsets (on top of body scales, which the
  // residual takes as given).
  kinematics::Model scaled = model;
  ASSERT_TRUE(kinematics::SetBodyScales(std::vector<double>(model.num_bodies(), 1.2), &scaled, &error)) << error;
  kinematics::Model reference = scaled;
  std::vector<double> factors(model.num_joints(), 1.0);
  for (int j = 0; j < model.num_joints(); ++j) {
    if (group[j] >= 0) factors[j] = s[group[j]];
  }
  ASSERT_TRUE(kinematics::ScaleJointOffsets(factors, &scaled, &error)) << error;
  kinematics::ModelData data(scaled);
  for (int state = 0; state < 5; ++state) {
    const Eigen::VectorXd q = RandomQ(model, &rng);
    kinematics::ForwardKinematics(scaled, q, &data);
    for (int j = 0; j < model.num_markers(); ++j) {
      const Eigen::Vector3d y = Eigen::Vector3d::Zero();
      auto cost = CalibratedMarkerResidual::Create(&reference, group, 2, j, y);
      const Eigen::Vector3d p_BM = scaled.markers()[j].p_BM;
      const double* parameters[] = {q.data(), s, p_BM.data()};
      Eigen::Vector3d e;
      ASSERT_TRUE(cost->Evaluate(parameters, e.data(), nullptr));
      EXPECT_LT((e - data.p_WM[j]).norm(), 1e-12) << model.markers()[j].name;
    }
  }
}

TEST(CalibratedMarkerResidual, JacobianMatchesNumericDiffAtRandomStates) {
  kinematics::Model model;
  std::string error;
  ASSERT_TRUE(testing::MakeTestModel(&model, &error)) << error;
  const std::vector<int> group = TestGroups(model);
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-6;
  double worst = 0;
  for (int state = 0; state < 20; ++state) {
    const int j = state % model.num_markers();
    Eigen::VectorXd q = RandomQ(model, &rng);
    Eigen::Vector2d s(1 + 0.2 * u(rng), 1 + 0.2 * u(rng));
    Eigen::Vector3d p_BM = model.markers()[j].p_BM + 0.02 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d y(0.3 * u(rng), 0.2, -0.5);
    auto cost = CalibratedMarkerResidual::Create(&model, group, 2, j, y);
    ASSERT_EQ(cost->parameter_block_sizes().size(), 3u);
    double* parameters[] = {q.data(), s.data(), p_BM.data()};
    const int sizes[] = {model.num_dofs(), 2, 3};
    std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>> J(3);
    std::vector<double*> jacobians(3);
    for (int b = 0; b < 3; ++b) {
      J[b].setConstant(3, sizes[b], 99.0);  // every entry must be written
      jacobians[b] = J[b].data();
    }
    Eigen::Vector3d e;
    ASSERT_TRUE(cost->Evaluate(parameters, e.data(), jacobians.data()));
    for (int b = 0; b < 3; ++b) {
      for (int c = 0; c < sizes[b]; ++c) {
        const double saved = parameters[b][c];
        Eigen::Vector3d plus, minus;
        parameters[b][c] = saved + h;
        ASSERT_TRUE(cost->Evaluate(parameters, plus.data(), nullptr));
        parameters[b][c] = saved - h;
        ASSERT_TRUE(cost->Evaluate(parameters, minus.data(), nullptr));
        parameters[b][c] = saved;
        const Eigen::Vector3d numeric = (plus - minus) / (2 * h);
        const double difference = (J[b].col(c) - numeric).cwiseAbs().maxCoeff();
        worst = std::max(worst, difference);
        EXPECT_LT(difference, 1e-6) << "state " << state << " block " << b << " column " << c;
      }
    }
    // Scales reach a marker only through the joints on its path: lower's markers depend on
    // group 0 (the shoulder) and group 1 (the elbow); the tip's on group 0 only (the wrist).
    if (model.markers()[j].body == model.FindBody("tip")) {
      EXPECT_EQ(J[1].col(1).norm(), 0.0);
      EXPECT_GT(J[1].col(0).norm(), 0.0);
    }
  }
  RecordProperty("worst_difference", std::to_string(worst));
}

TEST(CalibratedMarkerResidual, WithoutScaleGroupsHasTwoBlocksAndSkipsNullJacobians) {
  kinematics::Model model;
  std::string error;
  ASSERT_TRUE(testing::MakeTestModel(&model, &error)) << error;
  const int j = model.FindMarker("L2");
  auto cost = CalibratedMarkerResidual::Create(&model, std::vector<int>(model.num_joints(), -1), 0, j,
                                               Eigen::Vector3d(0.1, 0, 0));
  ASSERT_EQ(cost->parameter_block_sizes().size(), 2u);
  std::mt19937 rng(3);
  Eigen::VectorXd q = RandomQ(model, &rng);
  Eigen::Vector3d p_BM = model.markers()[j].p_BM;
  const double* parameters[] = {q.data(), p_BM.data()};
  Eigen::Matrix3d J_y;
  double* jacobians[] = {nullptr, J_y.data()};
  Eigen::Vector3d e;
  ASSERT_TRUE(cost->Evaluate(parameters, e.data(), jacobians));
  // Row-major 3x3 = R_WB^T in column-major storage: orthonormal either way.
  EXPECT_LT((J_y * J_y.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

}  // namespace
}  // namespace wavefit::residuals
