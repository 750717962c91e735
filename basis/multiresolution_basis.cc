#include "basis/multiresolution_basis.h"

#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>

#include "basis/bspline.h"
#include "basis/check.h"
#include "basis/wavelet.h"

namespace wavefit::basis {
namespace {

constexpr int kStride = kMaxDegree + 1;

bool WaveletLess(const FunctionId& a, const FunctionId& b) {
  return a.level != b.level ? a.level < b.level : a.index < b.index;
}

double KnotAt(int degree, int level, int i) {
  const int intervals = 1 << level;
  return std::ldexp(static_cast<double>(std::clamp(i - degree, 0, intervals)), -level);
}

}  // namespace

MultiresolutionBasis::MultiresolutionBasis(int degree, int coarse_level, int max_level)
    : degree_(degree), coarse_level_(coarse_level), max_level_(max_level) {
  WAVEFIT_BASIS_CHECK(IsValidDegree(degree), "degree out of range [1, 5]");
  WAVEFIT_BASIS_CHECK(coarse_level >= 0 && coarse_level <= max_level && max_level <= kMaxLevel,
                      "need 0 <= coarse_level <= max_level <= 14");
  num_coarse_ = NumBSplines(degree, coarse_level);
  for (int j = coarse_level; j < max_level; ++j) {
    Level level;
    level.p = RefinementMatrix(degree, j);
    level.q = WaveletMatrix(degree, j);
    const int n = 1 << j;
    level.first.resize(n);
    level.end.resize(n);
    for (int i = 0; i < n; ++i) {
      const int begin = level.q.outerIndexPtr()[i];
      const int stop = level.q.outerIndexPtr()[i + 1];
      level.first[i] = level.q.innerIndexPtr()[begin];
      level.end[i] = level.q.innerIndexPtr()[stop - 1] + 1;
    }
    level.position.assign(n, -1);
    levels_.push_back(std::move(level));
  }
  active_.reserve(num_coarse_);
  for (int i = 0; i < num_coarse_; ++i) active_.push_back({coarse_level, i, false});
}

int MultiresolutionBasis::num_fine() const { return NumBSplines(degree_, max_level_); }

double MultiresolutionBasis::Scale(int level) const {
  return std::ldexp(1.0, coarse_level_ - level);
}

bool MultiresolutionBasis::InRange(int level, int index) const {
  return level >= coarse_level_ && level < max_level_ && index >= 0 && index < (1 << level);
}

int MultiresolutionBasis::ActiveIndex(int level, int index) const {
  if (!InRange(level, index)) return -1;
  return levels_[level - coarse_level_].position[index];
}

void MultiresolutionBasis::RebuildPositions(int from) {
  for (int k = from; k < num_active(); ++k) {
    levels_[active_[k].level - coarse_level_].position[active_[k].index] = k;
  }
}

bool MultiresolutionBasis::AddWavelet(int level, int index) {
  if (!InRange(level, index) || ActiveIndex(level, index) >= 0) return false;
  const FunctionId id{level, index, true};
  const auto it = std::lower_bound(active_.begin() + num_coarse_, active_.end(), id, WaveletLess);
  const int at = static_cast<int>(it - active_.begin());
  active_.insert(it, id);
  ++levels_[level - coarse_level_].num_active;
  RebuildPositions(at);
  return true;
}

bool MultiresolutionBasis::RemoveWavelet(int level, int index) {
  const int at = ActiveIndex(level, index);
  if (at < 0) return false;
  active_.erase(active_.begin() + at);
  Level& lev = levels_[level - coarse_level_];
  lev.position[index] = -1;
  --lev.num_active;
  RebuildPositions(at);
  return true;
}

int MultiresolutionBasis::AddLevel(int level) {
  if (level < coarse_level_ || level >= max_level_) return 0;
  Level& lev = levels_[level - coarse_level_];
  int added = 0;
  for (int i = 0; i < (1 << level); ++i) {
    if (lev.position[i] < 0) {
      active_.push_back({level, i, true});
      lev.position[i] = 0;  // Marked; the real position is set below.
      ++added;
    }
  }
  if (added == 0) return 0;
  lev.num_active += added;
  std::sort(active_.begin() + num_coarse_, active_.end(), WaveletLess);
  RebuildPositions(num_coarse_);
  return added;
}

std::vector<int> MultiresolutionBasis::WaveletsCenteredIn(int level, double t0, double t1) const {
  std::vector<int> indices;
  if (level < coarse_level_ || level >= max_level_) return indices;
  const Level& lev = levels_[level - coarse_level_];
  for (int i = 0; i < (1 << level); ++i) {
    const double centre = 0.5 * (KnotAt(degree_, level + 1, lev.first[i]) +
                                 KnotAt(degree_, level + 1, lev.end[i] + degree_));
    if (centre >= t0 && centre <= t1) indices.push_back(i);
  }
  return indices;
}

std::pair<double, double> MultiresolutionBasis::Support(int active_index) const {
  WAVEFIT_BASIS_CHECK(active_index >= 0 && active_index < num_active(),
                      "active index out of range");
  const FunctionId& id = active_[active_index];
  if (!id.is_wavelet) {
    return {KnotAt(degree_, coarse_level_, id.index),
            KnotAt(degree_, coarse_level_, id.index + degree_ + 1)};
  }
  const Level& lev = levels_[id.level - coarse_level_];
  // Fine functions first .. end - 1 of level j + 1 cover [knot_first, knot_{end - 1 + m + 1}].
  return {KnotAt(degree_, id.level + 1, lev.first[id.index]),
          KnotAt(degree_, id.level + 1, lev.end[id.index] + degree_)};
}

void MultiresolutionBasis::EvaluateNonzero(double t,
                                           int derivative,
                                           std::vector<int>* active_indices,
                                           std::vector<double>* values) const {
  WAVEFIT_BASIS_CHECK(active_indices != nullptr && values != nullptr, "null output");
  WAVEFIT_BASIS_CHECK(derivative >= 0 && derivative <= degree_, "derivative must lie in [0, m]");
  active_indices->clear();
  values->clear();
  const int m = degree_;
  double raw[kStride * kStride];
  const int first = EvaluateBSplinesRaw(m, coarse_level_, t, derivative, raw);
  const double* row = raw + derivative * kStride;
  for (int k = 0; k <= m; ++k) {
    active_indices->push_back(first + k);
    values->push_back(row[k]);
  }
  for (int j = coarse_level_; j < max_level_; ++j) {
    const Level& lev = levels_[j - coarse_level_];
    if (lev.num_active == 0) continue;
    const int fine_first = EvaluateBSplinesRaw(m, j + 1, t, derivative, raw);
    // Windows [first_i, end_i) are nondecreasing in i: the wavelets overlapping fine functions
    // fine_first .. fine_first + m form one short run of indices.
    const auto lo = std::upper_bound(lev.end.begin(), lev.end.end(), fine_first);
    const auto hi = std::upper_bound(lev.first.begin(), lev.first.end(), fine_first + m);
    const double scale = Scale(j);
    const int* outer = lev.q.outerIndexPtr();
    const int* inner = lev.q.innerIndexPtr();
    const double* coefficients = lev.q.valuePtr();
    for (int i = static_cast<int>(lo - lev.end.begin());
         i < static_cast<int>(hi - lev.first.begin());
         ++i) {
      const int position = lev.position[i];
      if (position < 0) continue;
      double value = 0.0;
      for (int n = outer[i]; n < outer[i + 1]; ++n) {
        const int k = inner[n] - fine_first;
        if (k >= 0 && k <= m) value += coefficients[n] * row[k];
      }
      active_indices->push_back(position);
      values->push_back(scale * value);
    }
  }
}

Eigen::SparseMatrix<double> MultiresolutionBasis::Evaluate(const std::vector<double>& times,
                                                           int derivative) const {
  std::vector<Eigen::Triplet<double>> triplets;
  std::vector<int> indices;
  std::vector<double> values;
  for (int r = 0; r < static_cast<int>(times.size()); ++r) {
    EvaluateNonzero(times[r], derivative, &indices, &values);
    for (size_t k = 0; k < indices.size(); ++k) triplets.emplace_back(r, indices[k], values[k]);
  }
  Eigen::SparseMatrix<double> matrix(static_cast<int>(times.size()), num_active());
  matrix.setFromTriplets(triplets.begin(), triplets.end());
  return matrix;
}

Eigen::MatrixXd MultiresolutionBasis::Synthesize(const Eigen::MatrixXd& active_coefficients) const {
  WAVEFIT_BASIS_CHECK(active_coefficients.rows() == num_active(),
                      "Synthesize needs one row per active function");
  const int cols = static_cast<int>(active_coefficients.cols());
  Eigen::MatrixXd c = active_coefficients.topRows(num_coarse_);
  int next = num_coarse_;
  for (int j = coarse_level_; j < max_level_; ++j) {
    const Level& lev = levels_[j - coarse_level_];
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(1 << j, cols);
    const double scale = Scale(j);
    for (; next < num_active() && active_[next].level == j; ++next) {
      d.row(active_[next].index) = scale * active_coefficients.row(next);
    }
    Eigen::MatrixXd fine = lev.p * c;
    fine += lev.q * d;
    c = std::move(fine);
  }
  return c;
}

Eigen::SparseMatrix<double> MultiresolutionBasis::SynthesisMatrix() const {
  const int n = num_active();
  std::vector<Eigen::Triplet<double>> triplets;
  for (int i = 0; i < num_coarse_; ++i) triplets.emplace_back(i, i, 1.0);
  Eigen::SparseMatrix<double> s(num_coarse_, n);
  s.setFromTriplets(triplets.begin(), triplets.end());
  int next = num_coarse_;
  for (int j = coarse_level_; j < max_level_; ++j) {
    const Level& lev = levels_[j - coarse_level_];
    triplets.clear();
    const double scale = Scale(j);
    for (; next < n && active_[next].level == j; ++next) {
      triplets.emplace_back(active_[next].index, next, scale);
    }
    Eigen::SparseMatrix<double> d(1 << j, n);
    d.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SparseMatrix<double> fine = lev.p * s;
    fine += lev.q * d;
    s = std::move(fine);
  }
  return s;
}

Eigen::MatrixXd MultiresolutionBasis::Analyze(const Eigen::MatrixXd& fine_coefficients) const {
  WAVEFIT_BASIS_CHECK(num_active() == num_fine(),
                      "Analyze needs every wavelet of levels L .. K-1 active");
  WAVEFIT_BASIS_CHECK(fine_coefficients.rows() == num_fine(),
                      "Analyze needs NumBSplines(m, K) rows");
  const int cols = static_cast<int>(fine_coefficients.cols());
  Eigen::MatrixXd result(num_active(), cols);
  Eigen::MatrixXd c = fine_coefficients;
  for (int j = max_level_ - 1; j >= coarse_level_; --j) {
    const Level& lev = levels_[j - coarse_level_];
    const int n_coarse = static_cast<int>(lev.p.cols());
    const int n_wavelets = static_cast<int>(lev.q.cols());
    // [P^j Q^j] is square and invertible (two-scale relation).
    std::vector<Eigen::Triplet<double>> triplets;
    for (int k = 0; k < lev.p.outerSize(); ++k) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(lev.p, k); it; ++it) {
        triplets.emplace_back(it.row(), it.col(), it.value());
      }
    }
    for (int k = 0; k < lev.q.outerSize(); ++k) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(lev.q, k); it; ++it) {
        triplets.emplace_back(it.row(), n_coarse + it.col(), it.value());
      }
    }
    Eigen::SparseMatrix<double> pq(n_coarse + n_wavelets, n_coarse + n_wavelets);
    pq.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    lu.compute(pq);
    WAVEFIT_BASIS_CHECK(lu.info() == Eigen::Success, "[P Q] factorisation failed");
    const Eigen::MatrixXd x = lu.solve(c);
    const double inverse_scale = 1.0 / Scale(j);
    for (int i = 0; i < n_wavelets; ++i) {
      result.row(lev.position[i]) = inverse_scale * x.row(n_coarse + i);
    }
    c = x.topRows(n_coarse);
  }
  result.topRows(num_coarse_) = c;
  return result;
}

Eigen::SparseMatrix<double> MultiresolutionBasis::Omega(int derivative) const {
  WAVEFIT_BASIS_CHECK(derivative >= 0 && derivative <= degree_, "derivative must lie in [0, m]");
  const Eigen::SparseMatrix<double> s = SynthesisMatrix();
  const Eigen::SparseMatrix<double> gram = GramMatrix(degree_, max_level_, derivative);
  const Eigen::SparseMatrix<double> gs = gram * s;
  return Eigen::SparseMatrix<double>(s.transpose()) * gs;
}

int MultiresolutionBasis::finest_level() const {
  int finest = coarse_level_;
  for (const FunctionId& id : active_) {
    if (id.is_wavelet) finest = std::max(finest, id.level + 1);
  }
  return finest;
}

}  // namespace wavefit::basis
