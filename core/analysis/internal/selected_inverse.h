#pragma once

// Entries of the inverse of a sparse symmetric positive definite matrix on the pattern of its
// Cholesky factor, without forming the inverse (Takahashi, Fagan & Chen 1973): with
// P H P^T = L D L^T (L unit lower, D diagonal) and Z = (L D L^T)^-1,
//
//   Z_ij = -sum_{k in S_j} L_kj Z_ik   (i in S_j),   Z_jj = 1 / D_j - sum_{k in S_j} L_kj Z_kj,
//
// S_j the rows of L's column j below the diagonal, for j = n-1 down to 0. Every Z_ik needed lies
// on the pattern again (the elimination tree), so the cost is that of the factorisation.
// H^-1_ab = Z_(P a)(P b) is then available for any (a, b) on the pattern of H.

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

namespace wavefit::core::internal {

class SelectedInverse {
 public:
  /// @pre the factorisation succeeded.
  explicit SelectedInverse(const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>& ldlt);

  /// (H^-1)_ab, a and b in the original order. @pre (a, b) on the pattern of the factor
  /// (any entry of H is), else 0 is returned.
  double operator()(int a, int b) const;

 private:
  std::vector<int> permutation_;  // original index -> factor index
  Eigen::SparseMatrix<double> z_;  // strictly lower part of Z on L's pattern, column-major
  Eigen::VectorXd diagonal_;
};

}  // namespace wavefit::core::internal
