#pragma once

// The multiresolution basis of eq. (9) (Ude, Atkeson & Riley 2000, §3.1): the coarse B-splines
// phi^L_i of V^L(m) plus any active subset of the wavelets psi^j_i, L <= j < K, each multiplied
// by 2^(L - j) so that narrower wavelets do not get ever larger amplitudes. With every wavelet
// active the set spans V^K(m) (NumBSplines(m, K) = 2^K + m functions).
//
// The parameter t is normalised to [0, 1] and derivatives are taken with respect to it. The
// object is immutable apart from the active set; const methods are thread-safe.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <utility>
#include <vector>

namespace wavefit::basis {

/// One function of the basis. Coarse B-spline: level = coarse_level, is_wavelet = false, index in
/// [0, NumBSplines(m, L)). Wavelet: level j in [L, K), index in [0, 2^j), is_wavelet = true.
struct FunctionId {
  int level = 0;
  int index = 0;
  bool is_wavelet = false;
};

inline bool operator==(const FunctionId& a, const FunctionId& b) {
  return a.level == b.level && a.index == b.index && a.is_wavelet == b.is_wavelet;
}

class MultiresolutionBasis {
 public:
  /// Degree m in [1, 5], 0 <= coarse_level L <= max_level K <= 14 (abort otherwise; validate
  /// user input with IsValidDegree / IsValidLevel first). Starts with the coarse B-splines only.
  /// Precomputes P^j and Q^j for L <= j < K.
  MultiresolutionBasis(int degree, int coarse_level, int max_level);

  int degree() const { return degree_; }
  int coarse_level() const { return coarse_level_; }
  int max_level() const { return max_level_; }
  int num_coarse() const { return num_coarse_; }
  /// NumBSplines(m, K): the size of V^K, of Synthesize's output and of a full active set.
  int num_fine() const;
  /// Level of the finest knot grid the active functions live on: L with no wavelets, else
  /// 1 + the finest active wavelet level (wavelets of level j are splines of V^(j+1)). Every
  /// active function is a polynomial on each of its 2^finest_level() intervals.
  int finest_level() const;
  int num_active() const { return static_cast<int>(active_.size()); }

  /// Coarse B-splines first (by index), then active wavelets sorted by (level, index).
  const std::vector<FunctionId>& active() const { return active_; }

  /// Position of wavelet (level, index) in active(), or -1 when inactive or out of range.
  int ActiveIndex(int level, int index) const;

  /// Activates wavelet (level, index). False if already active or out of range. O(num_active).
  bool AddWavelet(int level, int index);
  /// Deactivates wavelet (level, index). False if not active or out of range. O(num_active).
  bool RemoveWavelet(int level, int index);
  /// Activates every wavelet of `level`; returns how many were added (0 if out of range).
  int AddLevel(int level);

  /// Indices i of the wavelets of `level` whose support centre lies in [t0, t1], ascending
  /// (empty if level is outside [L, K)).
  std::vector<int> WaveletsCenteredIn(int level, double t0, double t1) const;

  /// Support [begin, end] in [0, 1] of active function `active_index`.
  std::pair<double, double> Support(int active_index) const;

  /// The `derivative`-th derivative (0 <= derivative <= m) at t in [0, 1] of every active
  /// function whose support contains t (wavelets scaled by 2^(L - j)): positions in active(),
  /// ascending, and values. Cost O(m^2 (K - L) + number returned); no allocation once the output
  /// vectors have grown.
  void EvaluateNonzero(double t,
                       int derivative,
                       std::vector<int>* active_indices,
                       std::vector<double>* values) const;

  /// Rows = times (each in [0, 1]), columns = active functions: the derivative-th derivatives.
  Eigen::SparseMatrix<double> Evaluate(const std::vector<double>& times, int derivative) const;

  /// The equivalent B-spline coefficients in V^K of a combination of the active functions:
  /// active_coefficients has num_active() rows and any number of columns (e.g. DOFs); the result
  /// has num_fine() rows. Level by level, c^{j+1} = P^j c^j + Q^j (2^(L-j) d^j).
  Eigen::MatrixXd Synthesize(const Eigen::MatrixXd& active_coefficients) const;

  /// The sparse matrix S (num_fine() x num_active()) with Synthesize(x) = S x.
  Eigen::SparseMatrix<double> SynthesisMatrix() const;

  /// Exact inverse of Synthesize: V^K coefficients (num_fine() rows) to active coefficients.
  /// Requires every wavelet of levels L .. K-1 to be active (aborts otherwise).
  Eigen::MatrixXd Analyze(const Eigen::MatrixXd& fine_coefficients) const;

  /// Omega_ab = integral over [0, 1] of f_a^(r) f_b^(r) dt for the active (scaled) functions,
  /// 0 <= r <= m: S^T G^K_r S, exact up to rounding. Sparse (entries of functions with
  /// overlapping supports; the coarse/wavelet blocks for r = 0 are zero up to rounding by
  /// semiorthogonality but stored).
  Eigen::SparseMatrix<double> Omega(int derivative) const;

 private:
  struct Level {
    Eigen::SparseMatrix<double> p;  // P^j
    Eigen::SparseMatrix<double> q;  // Q^j (unit-norm columns, unscaled)
    std::vector<int> first;         // fine-coefficient window [first, end) of each wavelet
    std::vector<int> end;
    std::vector<int> position;  // index in active_, or -1
    int num_active = 0;
  };
  bool InRange(int level, int index) const;
  void RebuildPositions(int from);
  double Scale(int level) const;

  int degree_;
  int coarse_level_;
  int max_level_;
  int num_coarse_;
  std::vector<Level> levels_;  // levels_[j - L]
  std::vector<FunctionId> active_;
};

}  // namespace wavefit::basis
