#include "residuals/gap_acceleration_prior.h"

#include <ceres/problem.h>
#include <gtest/gtest.h>

#include <random>

#include "basis/multiresolution_basis.h"
#include "tests/residuals/numeric_jacobian.h"
#include "tests/residuals/test_model.h"

namespace wavefit::residuals {
namespace {

constexpr double kDuration = 2.0;  // s: the clip the normalised times stand for

TEST(GapAccelerationPrior, JacobianMatchesNumericDiffAtRandomStates) {
  kinematics::Model model;
  std::string error;
  ASSERT_TRUE(testing::MakeTestModel(&model, &error)) << error;
  basis::MultiresolutionBasis basis(3, 2, 4);
  basis.AddWavelet(2, 1);
  basis.AddWavelet(3, 3);
  CoefficientLayout layout(basis.num_active(), model.dof_chains());
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-3, 3);
  double largest = 0;
  for (int state = 0; state < 20; ++state) {
    Eigen::MatrixXd c(basis.num_active(), model.num_dofs());
    for (int i = 0; i < c.size(); ++i) c.data()[i] = u(rng);
    layout.FromMatrix(c);
    FrameBasis values;
    basis.EvaluateNonzero(0.05 * state, 2, &values.functions, &values.values);
    for (double& v : values.values) v /= kDuration * kDuration;
    const int chain = state % layout.num_chains();
    std::vector<double> weights(layout.chain_size(chain));
    for (size_t p = 0; p < weights.size(); ++p) weights[p] = (p + state) % 3 == 0 ? 0.0 : 1e-2 * (1 + p);
    std::vector<double*> blocks;
    auto cost = GapAccelerationPrior::Create(values, chain, weights, &layout, &blocks);
    std::vector<double> e(layout.chain_size(chain));
    ASSERT_TRUE(cost->Evaluate(blocks.data(), e.data(), nullptr));
    for (double v : e) largest = std::max(largest, std::abs(v));
    testing::ExpectJacobianMatchesNumeric(
        *cost, blocks, [](bool) {}, 1e-6, 1e-6, "state " + std::to_string(state));
  }
  EXPECT_GT(largest, 0.1) << "every residual was zero: the test checks nothing";
}

TEST(GapAccelerationPrior, IsTheWeightedSecondTimeDerivativeOfTheGapDofsOnly) {
  kinematics::Model model;
  std::string error;
  ASSERT_TRUE(testing::MakeTestModel(&model, &error)) << error;
  basis::MultiresolutionBasis basis(3, 2, 4);
  basis.AddWavelet(2, 2);
  CoefficientLayout layout(basis.num_active(), model.dof_chains());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd c(basis.num_active(), model.num_dofs());
  for (int i = 0; i < c.size(); ++i) c.data()[i] = u(rng);
  layout.FromMatrix(c);
  const int chain = 0;  // the base: six DOFs
  const std::vector<double> weights = {4.0, 0.0, 1.0, 0.0, 0.25, 9.0};
  // q_i(s) at the sample and around it, for central second differences in physical time.
  auto q = [&](double s) {
    FrameBasis values;
    basis.EvaluateNonzero(s, 0, &values.functions, &values.values);
    Eigen::VectorXd result = Eigen::VectorXd::Zero(model.num_dofs());
    for (size_t a = 0; a < values.functions.size(); ++a) result += values.values[a] * c.row(values.functions[a]).transpose();
    return result;
  };
  const double s = 0.37, h = 1e-3;
  const Eigen::VectorXd q_tt = (q(s + h) - 2 * q(s) + q(s - h)) / (h * h) / (kDuration * kDuration);
  FrameBasis second;
  basis.EvaluateNonzero(s, 2, &second.functions, &second.values);
  for (double& v : second.values) v /= kDuration * kDuration;
  std::vector<double*> blocks;
  auto cost = GapAccelerationPrior::Create(second, chain, weights, &layout, &blocks);
  std::vector<double> e(6);
  ASSERT_TRUE(cost->Evaluate(blocks.data(), e.data(), nullptr));
  for (int p = 0; p < 6; ++p) {
    const int dof = layout.chain_dofs(chain)[p];
    EXPECT_NEAR(e[p], std::sqrt(weights[p]) * q_tt[dof], 1e-4 * (1 + std::abs(q_tt[dof]))) << "DOF " << dof;
  }
  EXPECT_GT(q_tt.head(6).cwiseAbs().maxCoeff(), 0.1);
}

// Observations of the test tree at 10 Hz: every marker in every frame, except the tip's markers
// in frames [gap_start, gap_end).
Observations TreeObservations(const kinematics::Model& model, int frames, int gap_start, int gap_end) {
  Observations observations;
  observations.rate = 10;
  observations.num_model_markers = model.num_markers();
  for (int k = 0; k < frames; ++k) {
    observations.times.push_back(k / observations.rate);
    observations.frame_begin.push_back(static_cast<int>(observations.list.size()));
    for (int j = 0; j < model.num_markers(); ++j) {
      const bool tip = model.markers()[j].name[0] == 'T';
      if (tip && k >= gap_start && k < gap_end) continue;
      observations.list.push_back({k, j, Eigen::Vector3d::Zero()});
    }
  }
  observations.frame_begin.push_back(static_cast<int>(observations.list.size()));
  return observations;
}

int BlocksAdded(const GapAccelerationPriorOptions& options, int frames, int gap_start, int gap_end, int* unobserved) {
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(testing::MakeTestModel(&model, &error)) << error;
  const Observations observations = TreeObservations(model, frames, gap_start, gap_end);
  const std::vector<std::vector<bool>> observed = ObservedDofs(model, observations);
  *unobserved = 0;
  for (int k = 0; k < frames; ++k) {
    for (int dof = 0; dof < model.num_dofs(); ++dof) {
      if (!observed[k][dof]) {
        EXPECT_EQ(dof, model.FindDof("wrist")) << "frame " << k;
        ++*unobserved;
      }
    }
  }
  basis::MultiresolutionBasis basis(3, 2, 4);
  CoefficientLayout layout(basis.num_active(), model.dof_chains());
  ceres::Problem problem;
  TermContext context;
  context.model = &model;
  context.observations = &observations;
  context.basis = &basis;
  context.layout = &layout;
  context.start_time = 0;
  context.duration = observations.duration();
  context.frame_rate = observations.rate;
  context.frame_s = observations.NormalisedTimes();
  context.problem = &problem;
  const int added = GapAccelerationPriorTerm(options).AddTo(context);
  EXPECT_EQ(problem.NumResidualBlocks(), added);
  return added;
}

TEST(GapAccelerationPriorTerm, OneBlockPerFrameOfAClosedGapLongEnough) {
  GapAccelerationPriorOptions options;
  options.min_gap_s = 0.5;
  int unobserved = 0;
  EXPECT_EQ(BlocksAdded(options, 30, 10, 18, &unobserved), 8);  // 0.8 s: the wrist's chain only
  EXPECT_EQ(unobserved, 8);
  EXPECT_EQ(BlocksAdded(options, 30, 10, 13, &unobserved), 0);  // 0.3 s: too short
  EXPECT_EQ(unobserved, 3);
  EXPECT_EQ(BlocksAdded(options, 30, 20, 30, &unobserved), 0);  // open at the clip's end
  EXPECT_EQ(unobserved, 10);
  EXPECT_EQ(BlocksAdded(options, 30, 0, 0, &unobserved), 0);  // no gap
  EXPECT_EQ(unobserved, 0);
}

TEST(GapAccelerationPriorOptions, NamesTheBadField) {
  std::string error;
  EXPECT_TRUE(GapAccelerationPriorOptions{}.IsValid(&error));
  EXPECT_FALSE((GapAccelerationPriorOptions{0.0, 0.2}.IsValid(&error)));
  EXPECT_EQ(error.rfind("weight", 0), 0u) << error;
  EXPECT_FALSE((GapAccelerationPriorOptions{1e-6, -1}.IsValid(&error)));
  EXPECT_EQ(error.rfind("min_gap_s", 0), 0u) << error;
  EXPECT_FALSE((GapAccelerationPriorOptions{std::nan(""), 0.2}.IsValid(&error)));
}

}  // namespace
}  // namespace wavefit::residuals
