#include "basis/wavelet.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "basis/bspline.h"

namespace wavefit::basis {
namespace {

constexpr int kMaxTestLevel = 8;

Eigen::MatrixXd Dense(const Eigen::SparseMatrix<double>& a) { return Eigen::MatrixXd(a); }

// Direction of `v` scaled so that its first nonzero entry is +1.
Eigen::VectorXd Direction(const Eigen::VectorXd& v) {
  for (int i = 0; i < v.size(); ++i) {
    if (v[i] != 0.0) return v / v[i];
  }
  return v;
}

// Whether columns [first, end) of the constraint matrix (P^T G) admit a null vector: the smallest
// singular value of that block, relative to the largest, is ~0 (or there are fewer rows).
bool WindowHasNullVector(const Eigen::MatrixXd& constraints, int first, int end) {
  Eigen::MatrixXd block = constraints.middleCols(first, end - first);
  // Keep the rows the window touches, and equilibrate rows and columns: boundary B-splines are
  // much narrower than interior ones, which alone would spread the singular values.
  std::vector<int> rows;
  for (int r = 0; r < block.rows(); ++r) {
    if (block.row(r).cwiseAbs().maxCoeff() > 0.0) rows.push_back(r);
  }
  if (static_cast<int>(rows.size()) < block.cols()) return true;
  Eigen::MatrixXd touched(rows.size(), block.cols());
  for (size_t r = 0; r < rows.size(); ++r) touched.row(r) = block.row(rows[r]).normalized();
  for (int c = 0; c < touched.cols(); ++c) touched.col(c).normalize();
  block = touched;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(block);
  const Eigen::VectorXd s = svd.singularValues();
  return s[s.size() - 1] < 1e-9 * s[0];
}

TEST(WaveletMatrix, IsSemiorthogonalToCoarseBSplines) {
  double worst = 0.0;
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxTestLevel; ++j) {
      const Eigen::MatrixXd p = Dense(RefinementMatrix(m, j));
      const Eigen::MatrixXd g = Dense(GramMatrix(m, j + 1));
      const Eigen::MatrixXd q = Dense(WaveletMatrix(m, j));
      ASSERT_EQ(q.rows(), NumBSplines(m, j + 1));
      ASSERT_EQ(q.cols(), 1 << j);
      const Eigen::MatrixXd product = p.transpose() * g * q;
      const Eigen::MatrixXd magnitude = p.cwiseAbs().transpose() * g.cwiseAbs() * q.cwiseAbs();
      const double relative = product.cwiseAbs().maxCoeff() / magnitude.maxCoeff();
      worst = std::max(worst, relative);
      EXPECT_LT(relative, 1e-12) << "m=" << m << " j=" << j;
    }
  }
  std::printf("max relative |P^T G Q| = %.3g\n", worst);
}

TEST(WaveletMatrix, ColumnsHaveUnitL2Norm) {
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxTestLevel; ++j) {
      const Eigen::MatrixXd g = Dense(GramMatrix(m, j + 1));
      const Eigen::MatrixXd q = Dense(WaveletMatrix(m, j));
      const Eigen::VectorXd norms = (q.transpose() * g * q).diagonal();
      EXPECT_LT((norms.array() - 1.0).abs().maxCoeff(), 1e-12) << "m=" << m << " j=" << j;
    }
  }
}

TEST(WaveletMatrix, TwoScaleMatrixIsSquareAndWellConditioned) {
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxTestLevel; ++j) {
      const Eigen::MatrixXd p = Dense(RefinementMatrix(m, j));
      const Eigen::MatrixXd q = Dense(WaveletMatrix(m, j));
      ASSERT_EQ(p.cols() + q.cols(), p.rows());
      Eigen::MatrixXd pq(p.rows(), p.rows());
      pq << p, q;
      const Eigen::VectorXd s = Eigen::BDCSVD<Eigen::MatrixXd>(pq).singularValues();
      const double cond = s[0] / s[s.size() - 1];
      // Wavelet columns at unit function norm grow like 2^(j/2); a dependent column gives ~1e16.
      EXPECT_LT(cond, 300.0 * std::pow(2.0, 0.5 * j) * m) << "m=" << m << " j=" << j;
      if (j == 0 || j == 4 || j == kMaxTestLevel) {
        std::printf("m=%d j=%d cond([P Q]) = %.4g\n", m, j, cond);
      }
    }
  }
}

TEST(WaveletMatrix, MatchesPublishedCubicVectors) {
  const Eigen::VectorXd q0 = Dense(WaveletMatrix(3, 0)).col(0);
  Eigen::VectorXd expected0(5);
  expected0 << 1, -2, 3, -2, 1;
  EXPECT_LT((Direction(q0) - expected0).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(q0[0], 0.0);

  const Eigen::MatrixXd q1 = Dense(WaveletMatrix(3, 1));
  Eigen::VectorXd expected1(7);
  expected1 << 1368, -2064, 1793, -1053, 691, -240, 0;
  EXPECT_LT((Direction(q1.col(0)) - expected1 / 1368).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(q1(0, 0), 0.0);
  EXPECT_EQ(q1(6, 0), 0.0);
  EXPECT_LT((q1.col(1) - q1.col(0).reverse()).cwiseAbs().maxCoeff(), 1e-15);

  Eigen::VectorXd interior(11);
  interior << 1, -124, 1677, -7904, 18482, -24264, 18482, -7904, 1677, -124, 1;
  for (int j = 3; j <= kMaxTestLevel; ++j) {
    const Eigen::MatrixXd q = Dense(WaveletMatrix(3, j));
    for (int i = 3; i < (1 << j) - 3; ++i) {
      const int first = 2 * i - 3;
      EXPECT_LT((Direction(q.col(i).segment(first, 11)) - interior).cwiseAbs().maxCoeff(), 1e-6)
          << "j=" << j << " i=" << i;
      EXPECT_EQ(q.col(i).head(first).cwiseAbs().maxCoeff(), 0.0);
      if (first + 11 < q.rows()) {
        EXPECT_EQ(q.col(i).tail(q.rows() - first - 11).cwiseAbs().maxCoeff(), 0.0);
      }
    }
  }
}

TEST(WaveletMatrix, BoundaryAndInteriorSupportsHaveThePublishedWidths) {
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxTestLevel; ++j) {
      const std::vector<std::pair<int, int>> windows = WaveletWindows(m, j);
      const int nw = 1 << j;
      const int n1 = NumBSplines(m, j + 1);
      ASSERT_EQ(static_cast<int>(windows.size()), nw);
      // Far enough from the other end, the left half has the closed-form windows.
      if ((1 << j) < 2 * m + 2) continue;
      for (int i = 0; i < nw / 2; ++i) {
        const auto [first, end] = windows[i];
        if (end + m > (1 << (j + 1)) - m) continue;  // Touches the right boundary region.
        if (i < m) {
          EXPECT_EQ(first, i) << "m=" << m << " j=" << j << " i=" << i;
          EXPECT_EQ(end - first, 2 * m + 2 + i) << "m=" << m << " j=" << j << " i=" << i;
        } else {
          EXPECT_EQ(first, 2 * i - m) << "m=" << m << " j=" << j << " i=" << i;
          EXPECT_EQ(end - first, 3 * m + 2) << "m=" << m << " j=" << j << " i=" << i;
        }
      }
      for (int i = 0; i < nw; ++i) {
        EXPECT_EQ(windows[i].first, n1 - windows[nw - 1 - i].second);
      }
    }
  }
}

TEST(WaveletMatrix, RightHalfMirrorsLeftHalf) {
  for (int m = 1; m <= 5; ++m) {
    for (int j = 1; j <= kMaxTestLevel; ++j) {
      const Eigen::MatrixXd q = Dense(WaveletMatrix(m, j));
      const int nw = 1 << j;
      for (int i = 0; i < nw / 2; ++i) {
        EXPECT_EQ((q.col(nw - 1 - i) - q.col(i).reverse()).cwiseAbs().maxCoeff(), 0.0);
        // Sign convention: the first nonzero entry of a left-half column is positive.
        int k = 0;
        while (q(k, i) == 0.0) ++k;
        EXPECT_GT(q(k, i), 0.0) << "m=" << m << " j=" << j << " i=" << i;
      }
    }
  }
}

// Minimal support, checked independently with SVD ranks: every column's window admits a null
// vector while the windows one coefficient narrower on either side do not, and no window of
// width 2m + 1 anywhere admits one (so 2m + 2 is the smallest support there is).
TEST(WaveletMatrix, SupportsAreMinimal) {
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= 6; ++j) {
      const Eigen::MatrixXd p = Dense(RefinementMatrix(m, j));
      const Eigen::MatrixXd g = Dense(GramMatrix(m, j + 1));
      const Eigen::MatrixXd constraints = p.transpose() * g;
      const std::vector<std::pair<int, int>> windows = WaveletWindows(m, j);
      for (int i = 0; i < static_cast<int>(windows.size()); ++i) {
        const auto [first, end] = windows[i];
        EXPECT_TRUE(WindowHasNullVector(constraints, first, end));
        EXPECT_FALSE(WindowHasNullVector(constraints, first + 1, end))
            << "m=" << m << " j=" << j << " i=" << i;
        EXPECT_FALSE(WindowHasNullVector(constraints, first, end - 1))
            << "m=" << m << " j=" << j << " i=" << i;
      }
      const int n1 = NumBSplines(m, j + 1);
      if ((1 << j) < 2 * m + 2) continue;  // At the lowest levels both ends interact.
      for (int first = 0; first + 2 * m + 1 <= n1; ++first) {
        EXPECT_FALSE(WindowHasNullVector(constraints, first, first + 2 * m + 1))
            << "m=" << m << " j=" << j << " first=" << first;
      }
    }
  }
}

}  // namespace
}  // namespace wavefit::basis
