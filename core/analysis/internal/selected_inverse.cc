#include "core/analysis/internal/selected_inverse.h"

#include <algorithm>

#include <Eigen/Dense>

namespace wavefit::core::internal {

SelectedInverse::SelectedInverse(const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>& ldlt) {
  const Eigen::SparseMatrix<double>& l = ldlt.matrixL().nestedExpression();
  const Eigen::VectorXd d = ldlt.vectorD();
  const int n = static_cast<int>(l.cols());
  permutation_.resize(n);
  if (ldlt.permutationP().size() == n) {
    for (int i = 0; i < n; ++i) permutation_[i] = ldlt.permutationP().indices()[i];
  } else {
    for (int i = 0; i < n; ++i) permutation_[i] = i;
  }
  z_ = l;  // same pattern; values replaced below
  diagonal_.resize(n);
  const int* outer = z_.outerIndexPtr();
  const int* rows = z_.innerIndexPtr();
  const double* lx = l.valuePtr();
  double* zx = z_.valuePtr();
  // Supernodes: runs of columns whose rows below the run are the same (column c + 1 has column
  // c's rows without c + 1). The coefficients of one basis function on one chain form one, so
  // the recurrence runs on dense blocks (a gather of Z per run instead of per column).
  auto continues = [&](int c) {
    const int size = outer[c + 1] - outer[c];
    return size >= 1 && rows[outer[c]] == c + 1 && outer[c + 2] - outer[c + 1] == size - 1 &&
           std::equal(rows + outer[c] + 1, rows + outer[c + 1], rows + outer[c + 1]);
  };
  std::vector<int> starts = {0};
  for (int c = 0; c + 1 < n; ++c) {
    if (!continues(c)) starts.push_back(c + 1);
  }
  starts.push_back(n);
  std::vector<int> position(n, -1);  // row -> its place in the run's rows S
  Eigen::MatrixXd z_ss, l_sj, z_sj, z_jj;
  Eigen::MatrixXd l_jj;
  for (int node = static_cast<int>(starts.size()) - 2; node >= 0; --node) {
    const int j0 = starts[node], j1 = starts[node + 1], width = j1 - j0;
    // S: the rows of the run's last column (all below the run).
    const int* s_rows = rows + outer[j1 - 1];
    const int m = outer[j1] - outer[j1 - 1];
    for (int q = 0; q < m; ++q) position[s_rows[q]] = q;
    // Z_SS from the runs already done (S lies on their pattern: the elimination tree).
    z_ss.resize(m, m);
    for (int q = 0; q < m; ++q) {
      const int k = s_rows[q];
      z_ss(q, q) = diagonal_[k];
      for (int p = outer[k]; p < outer[k + 1]; ++p) {
        const int at = position[rows[p]];
        if (at >= 0) z_ss(at, q) = z_ss(q, at) = zx[p];
      }
    }
    // L_JJ (unit lower) and L_SJ.
    l_jj.setIdentity(width, width);
    l_sj.resize(m, width);
    for (int c = 0; c < width; ++c) {
      const int j = j0 + c, begin = outer[j];
      const int inside = width - 1 - c;  // rows j + 1 .. j1 - 1
      for (int r = 0; r < inside; ++r) l_jj(c + 1 + r, c) = lx[begin + r];
      for (int q = 0; q < m; ++q) l_sj(q, c) = lx[begin + inside + q];
    }
    // Z L = L^-T D^-1 is upper triangular: Z_SJ L_JJ + Z_SS L_SJ = 0 and
    // Z_JJ L_JJ + Z_SJ^T L_SJ = L_JJ^-T D_J^-1.
    // A run with nothing below it (the last) has an empty S: Eigen's triangular solve must not
    // see an empty right-hand side, whose data pointer is null.
    z_sj.resize(m, width);
    if (m > 0) {
      z_sj.noalias() = -z_ss * l_sj;
      l_jj.triangularView<Eigen::UnitLower>().solveInPlace<Eigen::OnTheRight>(z_sj);
    }
    z_jj = d.segment(j0, width).cwiseInverse().asDiagonal();
    l_jj.transpose().triangularView<Eigen::UnitUpper>().solveInPlace(z_jj);
    if (m > 0) z_jj.noalias() -= z_sj.transpose() * l_sj;
    l_jj.triangularView<Eigen::UnitLower>().solveInPlace<Eigen::OnTheRight>(z_jj);
    for (int c = 0; c < width; ++c) {
      const int j = j0 + c, begin = outer[j];
      const int inside = width - 1 - c;
      diagonal_[j] = z_jj(c, c);
      for (int r = 0; r < inside; ++r) zx[begin + r] = 0.5 * (z_jj(c + 1 + r, c) + z_jj(c, c + 1 + r));
      for (int q = 0; q < m; ++q) zx[begin + inside + q] = z_sj(q, c);
    }
    for (int q = 0; q < m; ++q) position[s_rows[q]] = -1;
  }
}

double SelectedInverse::operator()(int a, int b) const {
  int i = permutation_[a], j = permutation_[b];
  if (i == j) return diagonal_[i];
  if (i < j) std::swap(i, j);  // row i > column j
  const int* begin = z_.innerIndexPtr() + z_.outerIndexPtr()[j];
  const int* end = z_.innerIndexPtr() + z_.outerIndexPtr()[j + 1];
  const int* found = std::lower_bound(begin, end, i);
  if (found == end || *found != i) return 0;
  return z_.valuePtr()[found - z_.innerIndexPtr()];
}

}  // namespace wavefit::core::internal
