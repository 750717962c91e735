#include "core/analysis/internal/lambda_search.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/fit/fit_errors.h"
#include "core/fit/internal/robust_weights.h"

namespace wavefit::core::internal {

namespace {

// The squared marker error, each observation's weighted by `weights` when given (the data part
// of a reweighted linearisation, LinearizedFit::weights), m^2.
double SquaredError(const kinematics::Model& model,
                    const Observations& observations,
                    const Trajectory& trajectory,
                    const std::vector<double>& weights) {
  if (weights.empty()) {
    const FitErrors errors = ComputeFitErrors(model, observations, trajectory);
    return errors.marker_rms_m * errors.marker_rms_m * errors.observations;
  }
  const std::vector<double> norms =
      ResidualNorms(model, observations, trajectory.Evaluate(observations.times, 0));
  double sum = 0;
  for (size_t i = 0; i < norms.size(); ++i) sum += weights[i] * norms[i] * norms[i];
  return sum;
}

}  // namespace

LambdaCriterionModel::LambdaCriterionModel(const kinematics::Model& model,
                                           const Observations& observations,
                                           const FitOptions& options,
                                           const LinearizedFit& fit,
                                           const AutoLambdaOptions& auto_options)
    : model_(model),
      observations_(observations),
      options_(options),
      fit_(fit),
      auto_options_(auto_options),
      held_out_(auto_options.criterion != LambdaCriterion::kGcv),
      // Every matrix on the pattern of H, so that H(lambda) (and H(lambda) - A_f) is a sum of
      // value arrays and one symbolic factorisation serves every lambda.
      pattern_(fit.data_hessian + fit.fixed_hessian + fit.omega),
      omega_(Aligned(fit.omega)),
      omega_c_(fit.omega * fit.c),
      gradient_base_(fit.data_gradient + fit.fixed_gradient),
      matrix_(pattern_) {
  if (held_out_) {
    // Not pattern - omega - A_f: Omega at lambda = 1 dwarfs the data on fine wavelets, and the
    // difference would lose the data to rounding.
    for (const LinearizedFit::Fold& fold : fit.folds) {
      bases_.push_back(Aligned(fit.data_hessian + fit.fixed_hessian - fold.hessian));
    }
  } else {
    bases_.push_back(Aligned(fit.data_hessian + fit.fixed_hessian));
    probes_ = RademacherProbes(fit.num_coefficients(), auto_options.probes, auto_options.seed);
    data_probes_ = fit.data_hessian * probes_;
  }
  // Every matrix factorised shares the pattern of H: one symbolic analysis (the ordering, most
  // of a small factorisation's cost) serves every fold at every lambda.
  factor_.analyzePattern(pattern_);
}

Point LambdaCriterionModel::Evaluate(double lambda) {
  const Eigen::VectorXd gradient = gradient_base_ + lambda * omega_c_;
  Point point{lambda, 0, 0, 0, 0, 0, true, Eigen::VectorXd()};
  for (size_t f = 0; f < bases_.size(); ++f) {
    if (!Factorize(bases_[f], lambda)) {
      point.criterion = std::numeric_limits<double>::infinity();
      break;
    }
    if (held_out_) {
      const LinearizedFit::Fold& fold = fit_.folds[f];
      const Eigen::VectorXd delta = -factor_.solve(gradient - fold.gradient);
      point.criterion +=
          fold.squared_residual + 2 * fold.gradient.dot(delta) + delta.dot(fold.hessian * delta);
    } else {
      EvaluateGcv(lambda, gradient, &point);
    }
  }
  VLOG(1) << "lambda " << lambda << ": criterion " << point.criterion;
  return point;
}

Eigen::VectorXd LambdaCriterionModel::FullStep(double lambda) {
  if (!Factorize(Aligned(fit_.data_hessian + fit_.fixed_hessian), lambda)) return Eigen::VectorXd();
  return factor_.solve(gradient_base_ + lambda * omega_c_);
}

Eigen::SparseMatrix<double> LambdaCriterionModel::Aligned(
    const Eigen::SparseMatrix<double>& m) const {
  Eigen::SparseMatrix<double> out = m + 0.0 * pattern_;
  CHECK_EQ(out.nonZeros(), pattern_.nonZeros()) << "a part outside the pattern of H";
  return out;
}

bool LambdaCriterionModel::Factorize(const Eigen::SparseMatrix<double>& base, double lambda) {
  Eigen::Map<Eigen::VectorXd>(matrix_.valuePtr(), matrix_.nonZeros()) =
      Eigen::Map<const Eigen::VectorXd>(base.valuePtr(), base.nonZeros()) +
      lambda * Eigen::Map<const Eigen::VectorXd>(omega_.valuePtr(), omega_.nonZeros());
  factor_.factorize(matrix_);
  return factor_.info() == Eigen::Success;
}

void LambdaCriterionModel::EvaluateGcv(double lambda,
                                       const Eigen::VectorXd& gradient,
                                       Point* point) {
  const double n = fit_.num_data;
  point->step = factor_.solve(gradient);
  point->rss = SquaredError(model_,
                            observations_,
                            fit_.TrajectoryOf(fit_.c - point->step, model_.dof_names()),
                            fit_.weights);
  // The step's size in the joints (the basis is linear in the coefficients) and at the
  // markers (its Gauss-Newton image, J_d step).
  const Eigen::MatrixXd dq =
      fit_.TrajectoryOf(point->step, model_.dof_names()).Evaluate(observations_.times, 0);
  const int joints = static_cast<int>(dq.cols()) - 6;
  if (joints > 0)
    point->joint_change = std::sqrt(dq.rightCols(joints).squaredNorm() / dq.rows() / joints);
  point->marker_change =
      std::sqrt(std::max(point->step.dot(fit_.data_hessian * point->step), 0.0) / n);
  // Hutchinson: tr(H^-1 A) ~ mean over probes z of z^T H^-1 A z (H symmetric).
  point->trace = (factor_.solve(probes_).cwiseProduct(data_probes_)).sum() / auto_options_.probes;
  const double left = n - auto_options_.trace_factor * point->trace;
  point->criterion =
      left > 0 ? n * point->rss / (left * left) : std::numeric_limits<double>::infinity();
  point->admissible =
      !(auto_options_.max_joint_per_marker > 0) ||
      std::abs(lambda / options_.prior.lambda - 1) < 1e-9 ||
      point->joint_change <= auto_options_.max_joint_per_marker * point->marker_change;
}

LambdaSearch::LambdaSearch(LambdaCriterionModel* criterion, const AutoLambdaOptions& auto_options)
    : criterion_(criterion),
      step_(1.0 / auto_options.points_per_decade),
      low_(std::log10(auto_options.min_lambda)),
      high_(std::log10(auto_options.max_lambda)) {}

void LambdaSearch::FullGrid() {
  const int count = static_cast<int>(std::floor((high_ - low_) / step_ + 1e-9)) + 1;
  for (int i = 0; i < count; ++i) Evaluate(std::pow(10.0, low_ + i * step_));
}

void LambdaSearch::Walk(double fit_lambda) {
  const double centre = std::clamp(std::log10(fit_lambda), low_, high_);
  for (double x : {centre, centre - step_, centre + step_}) {
    if (Inside(x)) Evaluate(std::pow(10.0, x));
  }
  for (;;) {
    const double at = std::log10(Best().lambda);
    bool extended = false;
    for (double x : {at - step_, at + step_}) {
      if (Inside(x) && Find(x) == nullptr) {
        Evaluate(std::pow(10.0, x));
        extended = true;
      }
    }
    if (!extended) break;
  }
}

void LambdaSearch::Refine(LambdaRefinement refinement) {
  const double coarse = std::log10(Best().lambda);
  const Point* below = Find(coarse - step_);
  const Point* above = Find(coarse + step_);
  if (refinement == LambdaRefinement::kParabola && below != nullptr && above != nullptr) {
    // The vertex of the parabola through the minimum and its neighbours (in log lambda):
    // within half a step of the minimum, since the middle value is the lowest. One evaluation
    // where the midpoints take two; skipped when the vertex is the minimum itself.
    const double f0 = Best().criterion, fl = below->criterion, fh = above->criterion;
    const double curvature = fl - 2 * f0 + fh;
    if (std::isfinite(curvature) && curvature > 0) {
      const double offset = 0.5 * step_ * (fl - fh) / curvature;
      if (std::abs(offset) > 0.05 * step_) Evaluate(std::pow(10.0, coarse + offset));
    }
  } else {
    // The midpoints (in log lambda) on either side of the minimum.
    for (double side : {-0.5, 0.5}) {
      if (Inside(coarse + side * step_)) Evaluate(std::pow(10.0, coarse + side * step_));
    }
  }
}

void LambdaSearch::Sort() {
  std::sort(points_.begin(), points_.end(), [](const Point& a, const Point& b) {
    return a.lambda < b.lambda;
  });
}

const Point& LambdaSearch::Best() const {
  const bool any =
      std::any_of(points_.begin(), points_.end(), [](const Point& p) { return p.admissible; });
  return *std::min_element(points_.begin(), points_.end(), [&](const Point& a, const Point& b) {
    const bool a_in = a.admissible || !any, b_in = b.admissible || !any;
    if (a_in != b_in) return a_in;
    return a.criterion < b.criterion;
  });
}

const Point* LambdaSearch::Find(double log_lambda) const {
  for (const Point& point : points_) {
    if (std::abs(std::log10(point.lambda) - log_lambda) < 1e-6) return &point;
  }
  return nullptr;
}

}  // namespace wavefit::core::internal
