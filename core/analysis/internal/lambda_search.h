#pragma once

// The search of core/analysis/auto_lambda.cc for the smoothing weight: a Gauss-Newton model of
// the linearised fit (core/analysis/linearized_fit.h) that predicts the criterion at any lambda
// from one symbolic factorisation, and the walk over the log-lambda grid that evaluates it.

#include <Eigen/CholmodSupport>
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "core/analysis/auto_lambda.h"
#include "core/analysis/linearized_fit.h"
#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core::internal {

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
                       const AutoLambdaOptions& auto_options);

  // The criterion at `lambda`: the held-out folds' predicted squared error, or GCV with the
  // step's size in the joints and at the markers for the admissibility rule.
  Point Evaluate(double lambda);

  // The full-data step H(lambda)^-1 g(lambda), empty when H(lambda) does not factorise.
  Eigen::VectorXd FullStep(double lambda);

 private:
  using Llt = Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower>;

  Eigen::SparseMatrix<double> Aligned(const Eigen::SparseMatrix<double>& m) const;

  // Factorises base + lambda Omega. @returns whether it succeeded.
  bool Factorize(const Eigen::SparseMatrix<double>& base, double lambda);

  void EvaluateGcv(double lambda, const Eigen::VectorXd& gradient, Point* point);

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
  LambdaSearch(LambdaCriterionModel* criterion, const AutoLambdaOptions& auto_options);

  const std::vector<Point>& points() const { return points_; }

  // Every point of the grid.
  void FullGrid();

  // The criterion is unimodal in log lambda over the range that matters: walk from the fit's
  // own lambda by `step` in the descending direction until it rises (or the range ends).
  void Walk(double fit_lambda);

  // Below the grid's step around its minimum.
  void Refine(LambdaRefinement refinement);

  // In increasing lambda, the order the selection reports (and in which Best breaks ties).
  void Sort();

  // The lowest criterion among the admissible weights (all, if none is).
  const Point& Best() const;

 private:
  void Evaluate(double lambda) { points_.push_back(criterion_->Evaluate(lambda)); }
  bool Inside(double log_lambda) const {
    return log_lambda > low_ - 1e-9 && log_lambda < high_ + 1e-9;
  }
  const Point* Find(double log_lambda) const;

  LambdaCriterionModel* const criterion_;
  const double step_, low_, high_;
  std::vector<Point> points_;
};

}  // namespace wavefit::core::internal
