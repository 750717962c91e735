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
  const double n = fit.num_data;
  using Llt = Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower>;

  // Every matrix on the pattern of H, so that H(lambda) (and H(lambda) - A_f) is a sum of value
  // arrays and one symbolic factorisation serves every lambda.
  const Eigen::SparseMatrix<double> pattern = fit.data_hessian + fit.fixed_hessian + fit.omega;
  auto aligned = [&](const Eigen::SparseMatrix<double>& m) -> Eigen::SparseMatrix<double> {
    Eigen::SparseMatrix<double> out = m + 0.0 * pattern;
    CHECK_EQ(out.nonZeros(), pattern.nonZeros()) << "a part outside the pattern of H";
    return out;
  };
  const Eigen::SparseMatrix<double> omega = aligned(fit.omega);
  const Eigen::VectorXd omega_c = fit.omega * fit.c;
  const Eigen::VectorXd gradient_base = fit.data_gradient + fit.fixed_gradient;
  // The bases (lambda = 0 parts) of the matrices factorised: H, or H - A_f per fold.
  std::vector<Eigen::SparseMatrix<double>> bases;
  if (held_out) {
    // Not pattern - omega - A_f: Omega at lambda = 1 dwarfs the data on fine wavelets, and the
    // difference would lose the data to rounding.
    for (const LinearizedFit::Fold& fold : fit.folds) {
      bases.push_back(aligned(fit.data_hessian + fit.fixed_hessian - fold.hessian));
    }
  } else {
    bases.push_back(aligned(fit.data_hessian + fit.fixed_hessian));
  }
  // Every matrix factorised shares the pattern of H: one symbolic analysis (the ordering, most
  // of a small factorisation's cost) serves every fold at every lambda.
  Llt factor;
  factor.analyzePattern(pattern);
  const Eigen::MatrixXd probes =
      held_out ? Eigen::MatrixXd() : RademacherProbes(fit.num_coefficients(), auto_options.probes, auto_options.seed);
  const Eigen::MatrixXd data_probes = held_out ? Eigen::MatrixXd() : Eigen::MatrixXd(fit.data_hessian * probes);
  Eigen::SparseMatrix<double> matrix = pattern;

  struct Point {
    double lambda, criterion, rss, trace;
    double joint_change = 0, marker_change = 0;
    bool admissible = true;
    Eigen::VectorXd step;  // GCV: H(lambda)^-1 g(lambda), the Gauss-Newton step is -step
  };
  std::vector<Point> points;
  auto evaluate = [&](double lambda) {
    const Eigen::VectorXd gradient = gradient_base + lambda * omega_c;
    Point point{lambda, 0, 0, 0, 0, 0, true, Eigen::VectorXd()};
    for (size_t f = 0; f < bases.size(); ++f) {
      Eigen::Map<Eigen::VectorXd>(matrix.valuePtr(), matrix.nonZeros()) =
          Eigen::Map<const Eigen::VectorXd>(bases[f].valuePtr(), bases[f].nonZeros()) +
          lambda * Eigen::Map<const Eigen::VectorXd>(omega.valuePtr(), omega.nonZeros());
      factor.factorize(matrix);
      if (factor.info() != Eigen::Success) {
        point.criterion = std::numeric_limits<double>::infinity();
        break;
      }
      if (held_out) {
        const LinearizedFit::Fold& fold = fit.folds[f];
        const Eigen::VectorXd delta = -factor.solve(gradient - fold.gradient);
        point.criterion += fold.squared_residual + 2 * fold.gradient.dot(delta) + delta.dot(fold.hessian * delta);
      } else {
        point.step = factor.solve(gradient);
        point.rss = SquaredError(model, observations, fit.TrajectoryOf(fit.c - point.step, model.dof_names()),
                                 fit.weights);
        // The step's size in the joints (the basis is linear in the coefficients) and at the
        // markers (its Gauss-Newton image, J_d step).
        const Eigen::MatrixXd dq = fit.TrajectoryOf(point.step, model.dof_names()).Evaluate(observations.times, 0);
        const int joints = static_cast<int>(dq.cols()) - 6;
        if (joints > 0) point.joint_change = std::sqrt(dq.rightCols(joints).squaredNorm() / dq.rows() / joints);
        point.marker_change = std::sqrt(std::max(point.step.dot(fit.data_hessian * point.step), 0.0) / n);
        // Hutchinson: tr(H^-1 A) ~ mean over probes z of z^T H^-1 A z (H symmetric).
        point.trace = (factor.solve(probes).cwiseProduct(data_probes)).sum() / auto_options.probes;
        const double left = n - auto_options.trace_factor * point.trace;
        point.criterion = left > 0 ? n * point.rss / (left * left) : std::numeric_limits<double>::infinity();
        point.admissible = !(auto_options.max_joint_per_marker > 0) ||
                           std::abs(lambda / options.prior.lambda - 1) < 1e-9 ||
                           point.joint_change <= auto_options.max_joint_per_marker * point.marker_change;
      }
    }
    VLOG(1) << "lambda " << lambda << ": criterion " << point.criterion;
    points.push_back(std::move(point));
  };
  // The lowest criterion among the admissible weights (all, if none is).
  auto best_point = [&]() -> const Point& {
    const bool any = std::any_of(points.begin(), points.end(), [](const Point& p) { return p.admissible; });
    return *std::min_element(points.begin(), points.end(), [&](const Point& a, const Point& b) {
      const bool a_in = a.admissible || !any, b_in = b.admissible || !any;
      if (a_in != b_in) return a_in;
      return a.criterion < b.criterion;
    });
  };
  auto best = [&]() { return best_point().lambda; };
  const double step = 1.0 / auto_options.points_per_decade;  // decades
  const double low = std::log10(auto_options.min_lambda), high = std::log10(auto_options.max_lambda);
  auto inside = [&](double log_lambda) { return log_lambda > low - 1e-9 && log_lambda < high + 1e-9; };
  auto find = [&](double log_lambda) -> const Point* {
    for (const Point& point : points) {
      if (std::abs(std::log10(point.lambda) - log_lambda) < 1e-6) return &point;
    }
    return nullptr;
  };
  if (auto_options.full_grid) {
    const int count = static_cast<int>(std::floor((high - low) / step + 1e-9)) + 1;
    for (int i = 0; i < count; ++i) evaluate(std::pow(10.0, low + i * step));
  } else {
    // The criterion is unimodal in log lambda over the range that matters: walk from the fit's
    // own lambda by `step` in the descending direction until it rises (or the range ends).
    const double centre = std::clamp(std::log10(options.prior.lambda), low, high);
    for (double x : {centre, centre - step, centre + step}) {
      if (inside(x)) evaluate(std::pow(10.0, x));
    }
    for (;;) {
      const double at = std::log10(best());
      bool extended = false;
      for (double x : {at - step, at + step}) {
        if (inside(x) && find(x) == nullptr) {
          evaluate(std::pow(10.0, x));
          extended = true;
        }
      }
      if (!extended) break;
    }
  }
  const double coarse = std::log10(best());
  const Point* below = find(coarse - step);
  const Point* above = find(coarse + step);
  if (auto_options.refinement == LambdaRefinement::kParabola && below != nullptr && above != nullptr) {
    // The vertex of the parabola through the minimum and its neighbours (in log lambda): within
    // half a step of the minimum, since the middle value is the lowest. One evaluation where the
    // midpoints take two; skipped when the vertex is the minimum itself.
    const double f0 = best_point().criterion, fl = below->criterion, fh = above->criterion;
    const double curvature = fl - 2 * f0 + fh;
    if (std::isfinite(curvature) && curvature > 0) {
      const double offset = 0.5 * step * (fl - fh) / curvature;
      if (std::abs(offset) > 0.05 * step) evaluate(std::pow(10.0, coarse + offset));
    }
  } else {
    // The midpoints (in log lambda) on either side of the minimum.
    for (double side : {-0.5, 0.5}) {
      if (inside(coarse + side * step)) evaluate(std::pow(10.0, coarse + side * step));
    }
  }
  std::sort(points.begin(), points.end(), [](const Point& a, const Point& b) { return a.lambda < b.lambda; });
  for (const Point& point : points) {
    selection->lambdas.push_back(point.lambda);
    selection->criterion.push_back(point.criterion);
    selection->rss_m2.push_back(point.rss);
    selection->effective_parameters.push_back(point.trace);
    selection->joint_change_rad.push_back(point.joint_change);
    selection->marker_change_m.push_back(point.marker_change);
    selection->admissible.push_back(point.admissible);
  }
  selection->lambda = best();
  if (!std::isfinite(best_point().criterion)) {
    *error = "no lambda of the grid gave a finite cross-validation criterion";
    return false;
  }
  // The full-data step at the chosen weight: started from it, the exact solve needs a Ceres
  // iteration or two instead of walking from the default's solution. GCV computed it at every
  // weight; the held-out criteria factorised the reduced matrices only.
  const auto searched = Clock::now();
  Eigen::VectorXd full_step = best_point().step;
  if (full_step.size() == 0) {
    const Eigen::SparseMatrix<double> full_base = aligned(fit.data_hessian + fit.fixed_hessian);
    Eigen::Map<Eigen::VectorXd>(matrix.valuePtr(), matrix.nonZeros()) =
        Eigen::Map<const Eigen::VectorXd>(full_base.valuePtr(), full_base.nonZeros()) +
        selection->lambda * Eigen::Map<const Eigen::VectorXd>(omega.valuePtr(), omega.nonZeros());
    factor.factorize(matrix);
    if (factor.info() == Eigen::Success) full_step = factor.solve(gradient_base + selection->lambda * omega_c);
  }
  Eigen::MatrixXd solve_coefficients = trajectory.coefficients();
  selection->predicted_cost = std::numeric_limits<double>::quiet_NaN();
  if (full_step.size() == fit.num_coefficients()) {
    const Eigen::VectorXd predicted = fit.c - full_step;
    selection->predicted_cost = fit.Cost(predicted, selection->lambda);
    solve_coefficients = fit.TrajectoryOf(predicted, model.dof_names()).coefficients();
    const basis::LiftedBasis lifted(trajectory.basis());
    const bool lift = options.basis.lift_complete_levels && !options.compute_jacobian && lifted.lifts();
    if (lift) solve_coefficients = lifted.FromLifted(solve_coefficients);
  }
  VLOG(1) << "lambda selection: linearise " << std::chrono::duration<double>(linearised - started).count()
          << " s, " << points.size() << " weights " << std::chrono::duration<double>(searched - linearised).count()
          << " s, prediction " << std::chrono::duration<double>(Clock::now() - searched).count() << " s";
  selection->predicted_coefficients = std::move(solve_coefficients);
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
