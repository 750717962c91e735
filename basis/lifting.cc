#include "basis/lifting.h"

#include <cmath>
#include <vector>

namespace wavefit::basis {

namespace {

int CompleteLevel(const MultiresolutionBasis& basis) {
  std::vector<int> counts(basis.max_level() - basis.coarse_level(), 0);
  for (const FunctionId& id : basis.active()) {
    if (id.is_wavelet) counts[id.level - basis.coarse_level()]++;
  }
  int level = basis.coarse_level();
  while (level < basis.max_level() && counts[level - basis.coarse_level()] == (1 << level)) ++level;
  return level;
}

}  // namespace

LiftedBasis::LiftedBasis(const MultiresolutionBasis& basis)
    : original_(basis),
      level_(CompleteLevel(basis)),
      complete_(basis.degree(), basis.coarse_level(), level_),
      lifted_(basis.degree(), level_, basis.max_level()),
      scale_(std::ldexp(1.0, basis.coarse_level() - level_)) {
  for (int level = basis.coarse_level(); level < level_; ++level) complete_.AddLevel(level);
  for (const FunctionId& id : basis.active()) {
    if (id.is_wavelet && id.level >= level_) lifted_.AddWavelet(id.level, id.index);
  }
}

// active() lists the coarse B-splines, then the wavelets by (level, index): the complete levels
// come first, in the order of complete_; the remaining wavelets follow in the order of lifted_.
Eigen::MatrixXd LiftedBasis::ToLifted(const Eigen::MatrixXd& coefficients) const {
  const int head = complete_.num_active();
  const int tail = original_.num_active() - head;
  Eigen::MatrixXd lifted(lifted_.num_active(), coefficients.cols());
  lifted.topRows(complete_.num_fine()) = complete_.Synthesize(coefficients.topRows(head));
  lifted.bottomRows(tail) = scale_ * coefficients.bottomRows(tail);
  return lifted;
}

Eigen::MatrixXd LiftedBasis::FromLifted(const Eigen::MatrixXd& lifted_coefficients) const {
  const int head = complete_.num_active();
  const int tail = original_.num_active() - head;
  Eigen::MatrixXd coefficients(original_.num_active(), lifted_coefficients.cols());
  coefficients.topRows(head) = complete_.Analyze(lifted_coefficients.topRows(complete_.num_fine()));
  coefficients.bottomRows(tail) = lifted_coefficients.bottomRows(tail) / scale_;
  return coefficients;
}

}  // namespace wavefit::basis
