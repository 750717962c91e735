#include "core/analysis/internal/selected_inverse.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace wavefit::core::internal {
namespace {

// A random sparse SPD matrix: banded blocks plus a few dense rows (like the base DOFs).
Eigen::SparseMatrix<double> RandomSpd(int n, uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> value(-1, 1);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = std::max(0, i - 4); j <= i; ++j) a(i, j) = value(random);
    for (int j = 0; j < 2; ++j) a(i, j) = value(random);
  }
  Eigen::MatrixXd h = a * a.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  return h.sparseView();
}

TEST(SelectedInverse, MatchesTheDenseInverseOnThePatternOfTheMatrix) {
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    const Eigen::SparseMatrix<double> h = RandomSpd(60, seed);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(h);
    ASSERT_EQ(ldlt.info(), Eigen::Success);
    const SelectedInverse z(ldlt);
    const Eigen::MatrixXd inverse = Eigen::MatrixXd(h).inverse();
    int checked = 0;
    for (int k = 0; k < h.outerSize(); ++k) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(h, k); it; ++it) {
        EXPECT_NEAR(z(it.row(), it.col()), inverse(it.row(), it.col()), 1e-9 * inverse.cwiseAbs().maxCoeff())
            << "seed " << seed << " entry " << it.row() << "," << it.col();
        ++checked;
      }
    }
    EXPECT_GT(checked, 60 * 5);
  }
}

// Groups of columns with one pattern (as the coefficients of one basis function on one chain):
// the factor has supernodes of several columns, which the inversion treats as dense blocks.
TEST(SelectedInverse, MatchesTheDenseInverseWithGroupedColumns) {
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> value(-1, 1);
    const int blocks = 25, size = 4;
    const Eigen::MatrixXd pattern = Eigen::MatrixXd(RandomSpd(blocks, seed));
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(blocks * size, blocks * size);
    for (int i = 0; i < blocks; ++i) {
      for (int j = 0; j < blocks; ++j) {
        if (pattern(i, j) == 0) continue;
        for (int r = 0; r < size; ++r) {
          for (int c = 0; c < size; ++c) a(i * size + r, j * size + c) = value(random);
        }
      }
    }
    const Eigen::MatrixXd dense = a * a.transpose() + Eigen::MatrixXd::Identity(blocks * size, blocks * size);
    const Eigen::SparseMatrix<double> h = dense.sparseView();
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(h);
    ASSERT_EQ(ldlt.info(), Eigen::Success);
    const SelectedInverse z(ldlt);
    const Eigen::MatrixXd inverse = dense.inverse();
    for (int k = 0; k < h.outerSize(); ++k) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(h, k); it; ++it) {
        EXPECT_NEAR(z(it.row(), it.col()), inverse(it.row(), it.col()), 1e-9 * inverse.cwiseAbs().maxCoeff())
            << "seed " << seed << " entry " << it.row() << "," << it.col();
      }
    }
  }
}

}  // namespace
}  // namespace wavefit::core::internal
