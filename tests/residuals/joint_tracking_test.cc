#include "residuals/joint_tracking.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/residuals/numeric_jacobian.h"

namespace wavefit::residuals {
namespace {

TEST(JointTrackingResidual, JacobianMatchesNumericDiffAtRandomStates) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1, 1);
  for (int state = 0; state < 20; ++state) {
    const int width = 1 + state % 6, functions = 1 + state % 4;
    std::vector<double> values(functions);
    for (double& v : values) v = 0.5 + 0.5 * uniform(rng);
    Eigen::VectorXd target(width), weight(width);
    for (int p = 0; p < width; ++p) {
      target[p] = uniform(rng);
      weight[p] = p == 0 && state % 3 == 0 ? 0.0 : 1 + uniform(rng);
    }
    const auto cost = JointTrackingResidual::Create(values, target, weight);
    std::vector<std::vector<double>> storage(functions, std::vector<double>(width));
    std::vector<double*> blocks;
    for (auto& block : storage) {
      for (double& c : block) c = uniform(rng);
      blocks.push_back(block.data());
    }
    testing::ExpectJacobianMatchesNumeric(*cost, blocks, [](bool) {}, 1e-6, 1e-6,
                                          "state " + std::to_string(state));
  }
}

TEST(JointTrackingResidual, IsTheWeightedOffsetOfTheSplineFromTheTarget) {
  const std::vector<double> values = {0.25, 0.75};
  Eigen::VectorXd target(2), weight(2);
  target << 1.0, -2.0;
  weight << 4.0, 0.0;
  const auto cost = JointTrackingResidual::Create(values, target, weight);
  double c0[2] = {2.0, 5.0}, c1[2] = {2.0, 1.0};
  const double* blocks[2] = {c0, c1};
  double r[2];
  ASSERT_TRUE(cost->Evaluate(blocks, r, nullptr));
  EXPECT_NEAR(r[0], 2.0 * (2.0 - 1.0), 1e-15);
  EXPECT_EQ(r[1], 0.0);  // weight 0: free
}

TEST(JointTrackingOptions, RejectsMismatchedSizesAndNegativeWeights) {
  JointTrackingOptions options;
  options.targets = Eigen::MatrixXd::Zero(3, 4);
  options.weights = Eigen::VectorXd::Ones(4);
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.weights[2] = -1;
  EXPECT_FALSE(options.IsValid(&error));
  options.weights = Eigen::VectorXd::Ones(3);
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace wavefit::residuals
