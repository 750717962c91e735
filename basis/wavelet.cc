#include "basis/wavelet.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "basis/bspline.h"
#include "basis/check.h"

namespace wavefit::basis {
namespace {

struct Column {
  int first = 0;
  Eigen::VectorXd values;  // entries first .. first + size - 1
};

// Row range [row_begin, row_end) of the structural nonzeros of columns [first, end) of a
// column-major sparse matrix.
void RowRange(
    const Eigen::SparseMatrix<double>& a, int first, int end, int* row_begin, int* row_end) {
  *row_begin = a.rows();
  *row_end = 0;
  for (int k = first; k < end; ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, k); it; ++it) {
      *row_begin = std::min(*row_begin, static_cast<int>(it.row()));
      *row_end = std::max(*row_end, static_cast<int>(it.row()) + 1);
    }
  }
}

Eigen::MatrixXd DenseBlock(
    const Eigen::SparseMatrix<double>& a, int row_begin, int row_end, int col_begin, int col_end) {
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(row_end - row_begin, col_end - col_begin);
  for (int k = col_begin; k < col_end; ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, k); it; ++it) {
      if (it.row() >= row_begin && it.row() < row_end) {
        block(it.row() - row_begin, k - col_begin) = it.value();
      }
    }
  }
  return block;
}

// The left-half columns (all of them at level 0), each the unique-up-to-scale null vector of
// (P^T G)[:, s:e) on the narrowest window starting at s = max(i, 2i - m).
std::vector<Column> LeftColumns(int degree, int level) {
  const int m = degree;
  const int num_fine = NumBSplines(m, level + 1);
  const int num_wavelets = 1 << level;
  const Eigen::SparseMatrix<double> p = RefinementMatrix(m, level);
  const Eigen::SparseMatrix<double> gram = GramMatrix(m, level + 1, 0);
  const Eigen::SparseMatrix<double> constraints = Eigen::SparseMatrix<double>(p.transpose()) * gram;
  const int num_left = (num_wavelets + 1) / 2;
  std::vector<Column> columns(num_left);
  for (int i = 0; i < num_left; ++i) {
    const int first = std::max(i, 2 * i - m);
    int end = first + 1;
    int row_begin = 0;
    int row_end = 0;
    // The number of coarse functions constrained grows by at most one per added column, so the
    // first window with fewer constraints than coefficients has a one-dimensional null space
    // (the constraint rows are linearly independent: checked by the tests).
    for (;; ++end) {
      WAVEFIT_BASIS_CHECK(end <= num_fine, "no wavelet window found");
      RowRange(constraints, first, end, &row_begin, &row_end);
      if (row_end - row_begin < end - first) break;
    }
    const Eigen::MatrixXd block = DenseBlock(constraints, row_begin, row_end, first, end);
    // Null vector of block: the last column of the orthogonal factor of block^T = Q R.
    const int width = end - first;
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(block.transpose());
    const Eigen::MatrixXd orthogonal = qr.householderQ();
    Eigen::VectorXd q = orthogonal.col(width - 1);
    const Eigen::MatrixXd g = DenseBlock(gram, first, end, first, end);
    q /= std::sqrt(q.dot(g * q));
    const double threshold = 1e-12 * q.cwiseAbs().maxCoeff();
    for (int k = 0; k < width; ++k) {
      if (std::abs(q[k]) > threshold) {
        if (q[k] < 0.0) q = -q;
        break;
      }
    }
    columns[i].first = first;
    columns[i].values = q;
  }
  return columns;
}

}  // namespace

Eigen::SparseMatrix<double> WaveletMatrix(int degree, int level) {
  WAVEFIT_BASIS_CHECK(IsValidDegree(degree), "degree out of range [1, 5]");
  WAVEFIT_BASIS_CHECK(level >= 0 && level < kMaxLevel, "wavelet level out of range [0, 13]");
  const int num_fine = NumBSplines(degree, level + 1);
  const int num_wavelets = 1 << level;
  const std::vector<Column> left = LeftColumns(degree, level);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<size_t>(num_wavelets) * (3 * degree + 2));
  for (int i = 0; i < static_cast<int>(left.size()); ++i) {
    const Column& column = left[i];
    for (int k = 0; k < column.values.size(); ++k) {
      triplets.emplace_back(column.first + k, i, column.values[k]);
    }
    const int mirror = num_wavelets - 1 - i;
    if (mirror == i) continue;
    for (int k = 0; k < column.values.size(); ++k) {
      triplets.emplace_back(num_fine - 1 - (column.first + k), mirror, column.values[k]);
    }
  }
  Eigen::SparseMatrix<double> q(num_fine, num_wavelets);
  q.setFromTriplets(triplets.begin(), triplets.end());
  return q;
}

std::vector<std::pair<int, int>> WaveletWindows(int degree, int level) {
  const Eigen::SparseMatrix<double> q = WaveletMatrix(degree, level);
  std::vector<std::pair<int, int>> windows(q.cols());
  for (int i = 0; i < q.cols(); ++i) {
    const int begin = q.outerIndexPtr()[i];
    const int end = q.outerIndexPtr()[i + 1];
    windows[i] = {q.innerIndexPtr()[begin], q.innerIndexPtr()[end - 1] + 1};
  }
  return windows;
}

}  // namespace wavefit::basis
