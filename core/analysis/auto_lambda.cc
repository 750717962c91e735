#include "core/analysis/auto_lambda.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <glog/logging.h>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "basis/lifting.h"
#include "core/analysis/linearized_fit.h"
#include "core/fit/basis_problem.h"
#include "core/fit/fit_errors.h"
#include "core/fit/internal/robust_weights.h"

namespace wavefit::core {

namespace {

using Clock = std::chrono::steady_clock;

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
      internal::ResidualNorms(model, observations, trajectory.Evaluate(observations.times, 0));
  double sum = 0;
  for (size_t i = 0; i < norms.size(); ++i) sum += weights[i] * norms[i] * norms[i];
  return sum;
}

// Solves the fit's problem at `lambda` on the trajectory's basis from the coefficients `start`
// (the Gauss-Newton prediction at `lambda`).
std::shared_ptr<const BasisTrajectory> Resolve(const kinematics::Model& model,
                                               const Observations& observations,
                                               const FitOptions& options,
                                               const BasisTrajectory& trajectory,
                                               const Eigen::MatrixXd& start,
                                               double lambda,
                                               int iterations,
                                               std::map<std::string, std::vector<double>>* term_parameters,
                                               SolveSummary* summary) {
  BasisProblemOptions problem_options;
  problem_options.block_layout = options.solver.block_layout;
  problem_options.compress_frames = options.solver.compress_frames;
  problem_options.marker_loss = options.marker_loss;
  problem_options.lift_complete_levels = options.basis.lift_complete_levels && !options.compute_jacobian;
  problem_options.num_threads = options.solver.num_threads;
  residuals::TermParameters parameters;
  for (const auto& [name, values] : *term_parameters) parameters.Block(name, values);
  BasisProblem problem(model, observations, trajectory.basis(), start, problem_options, &parameters);
  problem.AddObservations();
  problem.AddSmoothnessPrior(options.prior.order, lambda);
  problem.AddSmoothnessPrior(1, options.prior.velocity_lambda);
  for (const auto& term : options.terms) problem.AddTerm(*term);
  ceres::Solver::Options solver = options.solver.ceres;
  solver.max_num_iterations = std::min(solver.max_num_iterations, iterations);
  problem.Solve(solver, summary);
  for (const auto& [name, values] : parameters.values()) (*term_parameters)[name] = values;
  return std::make_shared<const BasisTrajectory>(problem.trajectory());
}

// Observation indices of each fold: spans of span_s of one marker, dealt at random.
std::vector<std::vector<int>> HeldOutFolds(const Observations& observations, const AutoLambdaOptions& options) {
  if (options.criterion == LambdaCriterion::kHeldOutSamples) {
    std::vector<int> seen(observations.num_model_markers, 0);
    std::vector<std::vector<int>> folds(options.folds);
    for (size_t i = 0; i < observations.list.size(); ++i) {
      const int marker = observations.list[i].marker;
      folds[(seen[marker]++ + marker) % options.folds].push_back(static_cast<int>(i));
    }
    folds.resize(std::min(options.folds, options.evaluated_folds));
    return folds;
  }
  const int span_frames = std::max(1, static_cast<int>(std::lround(options.span_s * observations.rate)));
  const int spans_per_marker = observations.num_frames() / span_frames + 1;
  std::mt19937 random(options.seed);
  std::vector<int> fold_of(static_cast<size_t>(spans_per_marker) * observations.num_model_markers);
  for (size_t i = 0; i < fold_of.size(); ++i) fold_of[i] = static_cast<int>(i % options.folds);
  for (size_t i = fold_of.size(); i > 1; --i) std::swap(fold_of[i - 1], fold_of[random() % i]);
  std::vector<std::vector<int>> folds(options.folds);
  for (size_t i = 0; i < observations.list.size(); ++i) {
    const Observation& o = observations.list[i];
    folds[fold_of[static_cast<size_t>(o.marker) * spans_per_marker + o.frame / span_frames]].push_back(
        static_cast<int>(i));
  }
  folds.resize(std::min(options.folds, options.evaluated_folds));
  return folds;
}

// One weight of the grid: the criterion and what the selection reports of it.
struct Point {
  double lambda, criterion, rss, trace;
  double joint_change = 0, marker_change = 0;
  bool admissible = true;
  Eigen::VectorXd step;  // GCV: H(lambda)^-1 g(lambda), the Gauss-Newton step is -step
};

// The Gauss-Newton model of a linearised fit at any lambda: the matrices factorised (H, or
// H - A_f per held-out fold) and one factorisation that serves them all.
class LambdaCriterionModel {
 public:
  LambdaCriterionModel(const kinematics::Model& model,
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

  // The criterion at `lambda`: the held-out folds' predicted squared error, or GCV with the
  // step's size in the joints and at the markers for the admissibility rule.
  Point Evaluate(double lambda) {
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
        point.criterion += fold.squared_residual + 2 * fold.gradient.dot(delta) + delta.dot(fold.hessian * delta);
      } else {
        EvaluateGcv(lambda, gradient, &point);
      }
    }
    VLOG(1) << "lambda " << lambda << ": criterion " << point.criterion;
    return point;
  }

  // The full-data step H(lambda)^-1 g(lambda), empty when H(lambda) does not factorise.
  Eigen::VectorXd FullStep(double lambda) {
    if (!Factorize(Aligned(fit_.data_hessian + fit_.fixed_hessian), lambda)) return Eigen::VectorXd();
    return factor_.solve(gradient_base_ + lambda * omega_c_);
  }

 private:
  using Llt = Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower>;

  Eigen::SparseMatrix<double> Aligned(const Eigen::SparseMatrix<double>& m) const {
    Eigen::SparseMatrix<double> out = m + 0.0 * pattern_;
    CHECK_EQ(out.nonZeros(), pattern_.nonZeros()) << "a part outside the pattern of H";
    return out;
  }

  // Factorises base + lambda Omega. @returns whether it succeeded.
  bool Factorize(const Eigen::SparseMatrix<double>& base, double lambda) {
    Eigen::Map<Eigen::VectorXd>(matrix_.valuePtr(), matrix_.nonZeros()) =
        Eigen::Map<const Eigen::VectorXd>(base.valuePtr(), base.nonZeros()) +
        lambda * Eigen::Map<const Eigen::VectorXd>(omega_.valuePtr(), omega_.nonZeros());
    factor_.factorize(matrix_);
    return factor_.info() == Eigen::Success;
  }

  void EvaluateGcv(double lambda, const Eigen::VectorXd& gradient, Point* point) {
    const double n = fit_.num_data;
    point->step = factor_.solve(gradient);
    point->rss = SquaredError(model_, observations_, fit_.TrajectoryOf(fit_.c - point->step, model_.dof_names()),
                              fit_.weights);
    // The step's size in the joints (the basis is linear in the coefficients) and at the
    // markers (its Gauss-Newton image, J_d step).
    const Eigen::MatrixXd dq = fit_.TrajectoryOf(point->step, model_.dof_names()).Evaluate(observations_.times, 0);
    const int joints = static_cast<int>(dq.cols()) - 6;
    if (joints > 0) point->joint_change = std::sqrt(dq.rightCols(joints).squaredNorm() / dq.rows() / joints);
    point->marker_change = std::sqrt(std::max(point->step.dot(fit_.data_hessian * point->step), 0.0) / n);
    // Hutchinson: tr(H^-1 A) ~ mean over probes z of z^T H^-1 A z (H symmetric).
    point->trace = (factor_.solve(probes_).cwiseProduct(data_probes_)).sum() / auto_options_.probes;
    const double left = n - auto_options_.trace_factor * point->trace;
    point->criterion = left > 0 ? n * point->rss / (left * left) : std::numeric_limits<double>::infinity();
    point->admissible = !(auto_options_.max_joint_per_marker > 0) ||
                        std::abs(lambda / options_.prior.lambda - 1) < 1e-9 ||
                        point->joint_change <= auto_options_.max_joint_per_marker * point->marker_change;
  }

  const kinematics::Model& model_;
  const Observations& observations_;
  const FitOptions& options_;
  const LinearizedFit& fit_;
  const AutoLambdaOptions& auto_options_;
  const bool held_out_;
  const Eigen::SparseMatrix<double> pattern_;
  const Eigen::SparseMatrix<double> omega_;
  const Eigen::VectorXd omega_c_;
  const Eigen::VectorXd gradient_base_;
  std::vector<Eigen::SparseMatrix<double>> bases_;  // the lambda = 0 parts of the matrices
  Eigen::MatrixXd probes_, data_probes_;            // GCV's Hutchinson probes z and A z
  Eigen::SparseMatrix<double> matrix_;
  Llt factor_;
};

// The grid's points, searched in log lambda by `step` decades within [min_lambda, max_lambda].
class LambdaSearch {
 public:
  LambdaSearch(LambdaCriterionModel* criterion, const AutoLambdaOptions& auto_options)
      : criterion_(criterion),
        step_(1.0 / auto_options.points_per_decade),
        low_(std::log10(auto_options.min_lambda)),
        high_(std::log10(auto_options.max_lambda)) {}

  const std::vector<Point>& points() const { return points_; }

  // Every point of the grid.
  void FullGrid() {
    const int count = static_cast<int>(std::floor((high_ - low_) / step_ + 1e-9)) + 1;
    for (int i = 0; i < count; ++i) Evaluate(std::pow(10.0, low_ + i * step_));
  }

  // The criterion is unimodal in log lambda over the range that matters: walk from the fit's
  // own lambda by `step` in the descending direction until it rises (or the range ends).
  void Walk(double fit_lambda) {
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

  // Below the grid's step around its minimum.
  void Refine(LambdaRefinement refinement) {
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

  // In increasing lambda, the order the selection reports (and in which Best breaks ties).
  void Sort() {
    std::sort(points_.begin(), points_.end(), [](const Point& a, const Point& b) { return a.lambda < b.lambda; });
  }

  // The lowest criterion among the admissible weights (all, if none is).
  const Point& Best() const {
    const bool any = std::any_of(points_.begin(), points_.end(), [](const Point& p) { return p.admissible; });
    return *std::min_element(points_.begin(), points_.end(), [&](const Point& a, const Point& b) {
      const bool a_in = a.admissible || !any, b_in = b.admissible || !any;
      if (a_in != b_in) return a_in;
      return a.criterion < b.criterion;
    });
  }

 private:
  void Evaluate(double lambda) { points_.push_back(criterion_->Evaluate(lambda)); }
  bool Inside(double log_lambda) const { return log_lambda > low_ - 1e-9 && log_lambda < high_ + 1e-9; }
  const Point* Find(double log_lambda) const {
    for (const Point& point : points_) {
      if (std::abs(std::log10(point.lambda) - log_lambda) < 1e-6) return &point;
    }
    return nullptr;
  }

  LambdaCriterionModel* const criterion_;
  const double step_, low_, high_;
  std::vector<Point> points_;
};

void RecordPoints(const std::vector<Point>& points, LambdaSelection* selection) {
  for (const Point& point : points) {
    selection->lambdas.push_back(point.lambda);
    selection->criterion.push_back(point.criterion);
    selection->rss_m2.push_back(point.rss);
    selection->effective_parameters.push_back(point.trace);
    selection->joint_change_rad.push_back(point.joint_change);
    selection->marker_change_m.push_back(point.marker_change);
    selection->admissible.push_back(point.admissible);
  }
}

// The Gauss-Newton prediction at the chosen weight from the full-data step (the trajectory's own
// coefficients where it did not factorise): started from it, the exact solve needs a Ceres
// iteration or two instead of walking from the default's solution.
void Predict(const FitOptions& options,
             const LinearizedFit& fit,
             const BasisTrajectory& trajectory,
             const std::vector<std::string>& dof_names,
             const Eigen::VectorXd& full_step,
             LambdaSelection* selection) {
  Eigen::MatrixXd solve_coefficients = trajectory.coefficients();
  selection->predicted_cost = std::numeric_limits<double>::quiet_NaN();
  if (full_step.size() == fit.num_coefficients()) {
    const Eigen::VectorXd predicted = fit.c - full_step;
    selection->predicted_cost = fit.Cost(predicted, selection->lambda);
    solve_coefficients = fit.TrajectoryOf(predicted, dof_names).coefficients();
    const basis::LiftedBasis lifted(trajectory.basis());
    const bool lift = options.basis.lift_complete_levels && !options.compute_jacobian && lifted.lifts();
    if (lift) solve_coefficients = lifted.FromLifted(solve_coefficients);
  }
  selection->predicted_coefficients = std::move(solve_coefficients);
}

}  // namespace

bool ParseLambdaCriterion(const std::string& text, LambdaCriterion* criterion) {
  if (text == "gcv") *criterion = LambdaCriterion::kGcv;
  else if (text == "held_out_spans") *criterion = LambdaCriterion::kHeldOutSpans;
  else if (text == "held_out_samples") *criterion = LambdaCriterion::kHeldOutSamples;
  else return false;
  return true;
}

std::string LambdaCriterionName(LambdaCriterion criterion) {
  switch (criterion) {
    case LambdaCriterion::kGcv: return "gcv";
    case LambdaCriterion::kHeldOutSpans: return "held_out_spans";
    case LambdaCriterion::kHeldOutSamples: return "held_out_samples";
  }
  return "";
}

bool AutoLambdaOptions::IsValid(std::string* error) const {
  if (!(min_lambda > 0) || !(max_lambda > min_lambda) || !std::isfinite(max_lambda)) {
    *error = "min_lambda and max_lambda must satisfy 0 < min_lambda < max_lambda";
    return false;
  }
  if (points_per_decade < 1 || points_per_decade > 20) {
    *error = "points_per_decade must be 1..20, got " + std::to_string(points_per_decade);
    return false;
  }
  if (folds < 2 || folds > 50) {
    *error = "folds must be 2..50, got " + std::to_string(folds);
    return false;
  }
  if (evaluated_folds < 1 || evaluated_folds > folds) {
    *error = "evaluated_folds must be 1..folds, got " + std::to_string(evaluated_folds);
    return false;
  }
  if (!(span_s > 0) || !std::isfinite(span_s)) {
    *error = "span_s must be > 0";
    return false;
  }
  if (!(trace_factor >= 1) || !(trace_factor <= 3)) {
    *error = "trace_factor must be 1..3";
    return false;
  }
  if (!(max_joint_per_marker >= 0) || !std::isfinite(max_joint_per_marker)) {
    *error = "max_joint_per_marker must be >= 0 (0: off)";
    return false;
  }
  if (probes < 1 || probes > 1000) {
    *error = "probes must be 1..1000, got " + std::to_string(probes);
    return false;
  }
  if (final_iterations < 0 || final_iterations > 1000) {
    *error = "final_iterations must be 0..1000, got " + std::to_string(final_iterations);
    return false;
  }
  return true;
}

bool SelectLambda(const kinematics::Model& model,
                  const Observations& observations,
                  const FitOptions& options,
                  const BasisTrajectory& trajectory,
                  const std::map<std::string, std::vector<double>>& term_parameters,
                  const AutoLambdaOptions& auto_options,
                  LambdaSelection* selection,
                  std::string* error) {
  if (!auto_options.IsValid(error)) return false;
  const auto started = Clock::now();
  const bool held_out = auto_options.criterion != LambdaCriterion::kGcv;
  const std::vector<std::vector<int>> folds =
      held_out ? HeldOutFolds(observations, auto_options) : std::vector<std::vector<int>>();
  LinearizedFit fit;
  if (!LinearizeFit(model, observations, options, trajectory, term_parameters, &fit, error,
                    held_out ? &folds : nullptr, auto_options.data_weights)) {
    return false;
  }
  const auto linearised = Clock::now();
  *selection = LambdaSelection();
  selection->method = auto_options.criterion;
  selection->start_time = trajectory.start_time();
  selection->end_time = trajectory.end_time();

  LambdaCriterionModel criterion(model, observations, options, fit, auto_options);
  LambdaSearch search(&criterion, auto_options);
  if (auto_options.full_grid) {
    search.FullGrid();
  } else {
    search.Walk(options.prior.lambda);
  }
  search.Refine(auto_options.refinement);
  search.Sort();
  RecordPoints(search.points(), selection);
  const Point& best = search.Best();
  selection->lambda = best.lambda;
  if (!std::isfinite(best.criterion)) {
    *error = "no lambda of the grid gave a finite cross-validation criterion";
    return false;
  }
  const auto searched = Clock::now();
  // GCV computed the full-data step at every weight; the held-out criteria factorised the
  // reduced matrices only.
  Eigen::VectorXd full_step = best.step;
  if (full_step.size() == 0) full_step = criterion.FullStep(selection->lambda);
  Predict(options, fit, trajectory, model.dof_names(), full_step, selection);
  VLOG(1) << "lambda selection: linearise " << std::chrono::duration<double>(linearised - started).count()
          << " s, " << search.points().size() << " weights "
          << std::chrono::duration<double>(searched - linearised).count() << " s, prediction "
          << std::chrono::duration<double>(Clock::now() - searched).count() << " s";
  return true;
}

bool ApplyAutoLambda(const kinematics::Model& model,
                     const Observations& observations,
                     const FitOptions& options,
                     const WindowOptions& window_options,
                     const AutoLambdaOptions& auto_options,
                     FitResult* result,
                     AutoLambdaResult* selection,
                     std::string* error) {
  const auto start = Clock::now();
  std::vector<FitPiece> pieces;
  if (!SplitFit(observations, window_options, *result, &pieces, error)) {
    *error = "the automatic lambda " + *error;
    return false;
  }
  *selection = AutoLambdaResult();
  std::vector<std::shared_ptr<const Trajectory>> windows;
  std::map<std::string, std::vector<double>> term_parameters = result->term_parameters;
  double cost = 0;
  for (size_t i = 0; i < pieces.size(); ++i) {
    LambdaSelection window;
    if (!SelectLambda(model, pieces[i].observations, options, *pieces[i].trajectory, term_parameters, auto_options,
                      &window, error)) {
      if (pieces.size() > 1) *error = "window " + std::to_string(i + 1) + ": " + *error;
      return false;
    }
    selection->windows.push_back(std::move(window));
  }
  // When every window keeps the fit's own weight the fit stands as it is.
  bool kept = true;
  for (const LambdaSelection& window : selection->windows) {
    kept = kept && std::abs(window.lambda / options.prior.lambda - 1) < 1e-9;
  }
  for (size_t i = 0; i < pieces.size() && !kept; ++i) {
    const LambdaSelection& window = selection->windows[i];
    const BasisTrajectory& own = *pieces[i].trajectory;
    if (auto_options.final_iterations == 0 && std::isfinite(window.predicted_cost)) {
      windows.push_back(std::make_shared<const BasisTrajectory>(own.basis(), window.predicted_coefficients,
                                                                model.dof_names(), own.start_time(),
                                                                own.duration()));
      cost += window.predicted_cost;
      continue;
    }
    SolveSummary summary;
    windows.push_back(Resolve(model, pieces[i].observations, options, own, window.predicted_coefficients,
                              window.lambda, std::max(auto_options.final_iterations, 1), &term_parameters,
                              &summary));
    result->iterations += summary.iterations;
    result->solver_seconds += summary.seconds;
    result->termination = summary.termination;
    cost += summary.cost;
  }
  if (!kept) {
    if (windows.size() == 1) {
      result->trajectory = windows.front();
    } else {
      auto blended = std::dynamic_pointer_cast<const BlendedTrajectory>(result->trajectory);
      result->trajectory = std::make_shared<const BlendedTrajectory>(std::move(windows), blended->blends());
    }
    result->final_cost = cost;
    result->term_parameters = term_parameters;
  }
  selection->seconds = std::chrono::duration<double>(Clock::now() - start).count();
  result->total_seconds += selection->seconds;
  return true;
}

}  // namespace wavefit::core
