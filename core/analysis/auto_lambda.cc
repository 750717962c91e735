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
#include "core/analysis/internal/lambda_search.h"

namespace wavefit::core {

namespace {

using Clock = std::chrono::steady_clock;
using internal::LambdaCriterionModel;
using internal::LambdaSearch;
using internal::Point;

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
