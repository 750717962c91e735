#include "basis/lifting.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "basis/multiresolution_basis.h"

namespace wavefit::basis {
namespace {

// sum_a c_a phi_a^(r)(t), densely, at each time.
Eigen::MatrixXd EvaluateCombination(const MultiresolutionBasis& basis,
                                    const Eigen::MatrixXd& coefficients,
                                    const std::vector<double>& times,
                                    int derivative) {
  return Eigen::MatrixXd(basis.Evaluate(times, derivative)) * coefficients;
}

std::vector<double> Times(int n) {
  std::vector<double> times;
  for (int i = 0; i <= n; ++i) times.push_back(static_cast<double>(i) / n);
  return times;
}

// Coarse level complete up to `complete` (exclusive), then a random subset of finer wavelets.
MultiresolutionBasis RandomBasis(int degree, int coarse, int complete, int max_level, std::mt19937* rng) {
  MultiresolutionBasis basis(degree, coarse, max_level);
  for (int level = coarse; level < complete; ++level) basis.AddLevel(level);
  std::bernoulli_distribution keep(0.4);
  for (int level = complete; level < max_level; ++level) {
    for (int i = 0; i < (1 << level); ++i) {
      if (keep(*rng)) basis.AddWavelet(level, i);
    }
  }
  return basis;
}

TEST(LiftedBasis, SameFunctionAndExactRoundTrip) {
  std::mt19937 rng(7);
  for (int degree = 1; degree <= 5; ++degree) {
    for (int coarse = 0; coarse <= 3; ++coarse) {
      for (int complete = coarse; complete <= coarse + 3; ++complete) {
        const int max_level = coarse + 4;
        const MultiresolutionBasis basis = RandomBasis(degree, coarse, complete, max_level, &rng);
        const LiftedBasis lifted(basis);
        // Lifted at least as far as the levels made complete; beyond, a random level is
        // complete only if every wavelet happened to be kept.
        int expected = complete;
        while (expected < max_level) {
          bool all = true;
          for (int i = 0; i < (1 << expected); ++i) all = all && basis.ActiveIndex(expected, i) >= 0;
          if (!all) break;
          ++expected;
        }
        EXPECT_EQ(lifted.level(), expected);
        EXPECT_EQ(lifted.lifts(), lifted.level() > coarse);
        EXPECT_EQ(lifted.basis().coarse_level(), lifted.level());
        Eigen::MatrixXd c = Eigen::MatrixXd::Random(basis.num_active(), 3);
        const Eigen::MatrixXd c_lifted = lifted.ToLifted(c);
        ASSERT_EQ(c_lifted.rows(), lifted.basis().num_active());
        const std::vector<double> times = Times(97);
        for (int r = 0; r <= degree; ++r) {
          const Eigen::MatrixXd original = EvaluateCombination(basis, c, times, r);
          const Eigen::MatrixXd equivalent = EvaluateCombination(lifted.basis(), c_lifted, times, r);
          EXPECT_LT((original - equivalent).cwiseAbs().maxCoeff(),
                    1e-9 * std::max(1.0, original.cwiseAbs().maxCoeff()))
              << "degree " << degree << " L " << coarse << " complete " << complete << " r " << r;
        }
        EXPECT_LT((lifted.FromLifted(c_lifted) - c).cwiseAbs().maxCoeff(), 1e-9);
      }
    }
  }
}

TEST(LiftedBasis, LevelIsTheFirstIncompleteOne) {
  MultiresolutionBasis basis(3, 2, 7);
  basis.AddLevel(2);
  basis.AddLevel(3);
  for (int i = 0; i < 15; ++i) basis.AddWavelet(4, i);  // 15 of 16: level 4 incomplete
  basis.AddLevel(5);                                     // complete, but above a gap
  const LiftedBasis lifted(basis);
  EXPECT_EQ(lifted.level(), 4);
  EXPECT_EQ(lifted.basis().num_coarse(), (1 << 4) + 3);
  EXPECT_EQ(lifted.basis().num_active(), (1 << 4) + 3 + 15 + 32);

  MultiresolutionBasis coarse_only(3, 2, 7);
  EXPECT_FALSE(LiftedBasis(coarse_only).lifts());
  EXPECT_EQ(LiftedBasis(coarse_only).basis().num_active(), coarse_only.num_active());
}

TEST(LiftedBasis, FewerFunctionsTouchEachTime) {
  // Why it is faster: with levels 3 and 4 complete, a time touches 4 B-splines of V^5 instead
  // of 4 coarse B-splines plus every level-3 wavelet and most level-4 ones.
  MultiresolutionBasis basis(3, 3, 8);
  basis.AddLevel(3);
  basis.AddLevel(4);
  const LiftedBasis lifted(basis);
  std::vector<int> functions, lifted_functions;
  std::vector<double> values;
  basis.EvaluateNonzero(0.5, 0, &functions, &values);
  lifted.basis().EvaluateNonzero(0.5, 0, &lifted_functions, &values);
  EXPECT_EQ(lifted_functions.size(), 4u);
  EXPECT_GT(functions.size(), 15u);
}

}  // namespace
}  // namespace wavefit::basis
