#pragma once

// An equivalent, sparser basis for solving. When every wavelet of levels L..J-1 is active, the
// coarse B-splines of V^L and those wavelets span V^J exactly (V^(j+1) = V^j + W^j), so they can
// be replaced by the 2^J + m B-splines of V^J, which have local support: a time t then touches
// m + 1 of them instead of the m + 1 coarse B-splines plus every overlapping wavelet of the
// complete levels (all 2^L of level L when L is small). The wavelets of levels >= J are kept as
// they are. Same subspace, so a least-squares problem over it has the same minimum, with far
// fewer nonzeros in J^T J. Coefficients convert exactly both ways (synthesis and analysis).

#include <Eigen/Core>

#include "basis/multiresolution_basis.h"

namespace wavefit::basis {

class LiftedBasis {
 public:
  /// Lifts `basis` (copied; later changes to it are not seen).
  explicit LiftedBasis(const MultiresolutionBasis& basis);

  /// J: the finest level such that every wavelet of levels L..J-1 of the original is active
  /// (L when level L is incomplete; then the lifted basis equals the original).
  int level() const { return level_; }
  bool lifts() const { return level_ > original_.coarse_level(); }

  /// The lifted basis: the B-splines of V^J, then the original's active wavelets of levels
  /// >= J (each scaled by 2^(J - j), i.e. 2^(J - L) times the original's function).
  const MultiresolutionBasis& basis() const { return lifted_; }

  /// Coefficients over the original's active functions (rows) to the lifted basis, and back.
  /// Both represent the same function: sum_a c_a phi_a = sum_b c'_b phi'_b.
  Eigen::MatrixXd ToLifted(const Eigen::MatrixXd& coefficients) const;
  Eigen::MatrixXd FromLifted(const Eigen::MatrixXd& lifted_coefficients) const;

 private:
  MultiresolutionBasis original_;
  int level_;
  MultiresolutionBasis complete_;  // V^L plus all wavelets of levels L..J-1: spans V^J
  MultiresolutionBasis lifted_;
  double scale_;                   // original wavelet = scale_ * lifted wavelet (j >= J)
};

}  // namespace wavefit::basis
