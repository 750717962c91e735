#include "core/analysis/uncertainty.h"

#include <Eigen/SparseCholesky>
#include <glog/logging.h>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/analysis/internal/selected_inverse.h"
#include "core/analysis/linearized_fit.h"
#include "core/fit/blend.h"
#include "core/fit/fit_errors.h"
#include "core/fit/internal/robust_weights.h"

namespace wavefit::core {

namespace {

using Clock = std::chrono::steady_clock;

// sigma of one window's fit at `times` (each inside the window), times x DOFs.
bool WindowSigma(const kinematics::Model& model,
                 const FitPiece& piece,
                 const FitOptions& options,
                 const std::map<std::string, std::vector<double>>& term_parameters,
                 DataWeights data_weights,
                 const std::vector<double>& times,
                 Eigen::MatrixXd* sigma,
                 double* residual_sigma,
                 double* effective_parameters,
                 std::string* error) {
  const auto t0 = Clock::now();
  LinearizedFit fit;
  if (!LinearizeFit(model, piece.observations, options, *piece.trajectory, term_parameters, &fit, error, nullptr,
                    data_weights)) {
    return false;
  }
  const auto linearised = Clock::now();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(fit.Hessian(options.prior.lambda));
  VLOG(1) << "uncertainty: linearise " << std::chrono::duration<double>(linearised - t0).count() << " s, factor "
          << std::chrono::duration<double>(Clock::now() - linearised).count() << " s, " << ldlt.matrixL().nestedExpression().nonZeros() << " in L";
  if (ldlt.info() != Eigen::Success) {
    *error = "uncertainty: the Gauss-Newton matrix is not positive definite";
    return false;
  }
  const auto t1 = Clock::now();
  const internal::SelectedInverse inverse(ldlt);
  const auto t2 = Clock::now();
  // tr A = tr(H^-1 J_d^T J_d) exactly, as n - tr(H^-1 (F + lambda Omega)) since H = J_d^T J_d +
  // F + lambda Omega: the prior and the terms couple far fewer coefficients than the markers (a
  // quarter of the lookups on a 3 s clip), and both lie on the pattern of H. Both are
  // symmetric: the lower triangle, off-diagonal entries twice.
  const Eigen::SparseMatrix<double> rest = fit.fixed_hessian + options.prior.lambda * fit.omega;
  double trace = fit.num_coefficients();
  for (int k = 0; k < rest.outerSize(); ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(rest, k); it; ++it) {
      if (it.row() < it.col()) continue;
      trace -= (it.row() == it.col() ? 1 : 2) * inverse(static_cast<int>(it.row()), static_cast<int>(it.col())) *
               it.value();
    }
  }
  // The residual variance of the problem H belongs to: weighted like its data part.
  double rss = 0;
  if (fit.weights.empty()) {
    const FitErrors errors = ComputeFitErrors(model, piece.observations, *piece.trajectory);
    rss = errors.marker_rms_m * errors.marker_rms_m * errors.observations;
  } else {
    const std::vector<double> norms = internal::ResidualNorms(
        model, piece.observations, piece.trajectory->Evaluate(piece.observations.times, 0));
    for (size_t i = 0; i < norms.size(); ++i) rss += fit.weights[i] * norms[i] * norms[i];
  }
  const double dof_left = std::max(fit.num_data - trace, 1.0);
  const double variance = rss / dof_left;
  *residual_sigma = std::sqrt(variance);
  *effective_parameters = trace;

  const int num_dofs = fit.num_dofs;
  // Basis functions nonzero at each time, once.
  std::vector<std::vector<int>> functions(times.size());
  std::vector<std::vector<double>> values(times.size());
  for (size_t i = 0; i < times.size(); ++i) {
    const double s = std::clamp((times[i] - fit.start_time) / fit.duration, 0.0, 1.0);
    fit.basis.EvaluateNonzero(s, 0, &functions[i], &values[i]);
  }
  const auto t3 = Clock::now();
  // phi^T (H^-1)_dd phi per DOF: the block of the nonzero functions' entries is gathered once
  // per set of functions (consecutive times share one until a knot passes), each pair once.
  sigma->setZero(times.size(), num_dofs);
  Eigen::MatrixXd block;  // pairs x slots
  for (size_t i = 0; i < times.size(); ++i) {
    const std::vector<int>& f = functions[i];
    const int count = static_cast<int>(f.size());
    if (i == 0 || f != functions[i - 1]) {
      block.resize(count * (count + 1) / 2, num_dofs);
      int pair = 0;
      for (int x = 0; x < count; ++x) {
        for (int y = x; y < count; ++y, ++pair) {
          for (int slot = 0; slot < num_dofs; ++slot) {
            block(pair, slot) = (x == y ? 1 : 2) * inverse(f[x] * num_dofs + slot, f[y] * num_dofs + slot);
          }
        }
      }
    }
    Eigen::VectorXd products(count * (count + 1) / 2);
    int pair = 0;
    for (int x = 0; x < count; ++x) {
      for (int y = x; y < count; ++y, ++pair) products[pair] = values[i][x] * values[i][y];
    }
    const Eigen::VectorXd v = block.transpose() * products;
    for (int slot = 0; slot < num_dofs; ++slot) {
      (*sigma)(static_cast<Eigen::Index>(i), fit.slot_dof[slot]) = std::sqrt(std::max(v[slot], 0.0) * variance);
    }
  }
  VLOG(1) << "uncertainty: linearise and factor " << std::chrono::duration<double>(t1 - t0).count()
          << " s, selected inverse " << std::chrono::duration<double>(t2 - t1).count() << " s, trace and basis "
          << std::chrono::duration<double>(t3 - t2).count() << " s, sigma "
          << std::chrono::duration<double>(Clock::now() - t3).count() << " s";
  return true;
}

}  // namespace

bool UncertaintyOptions::IsValid(std::string* error) const {
  if (!(threshold_rad > 0) || !(threshold_m > 0)) {
    *error = "threshold_rad and threshold_m must be > 0";
    return false;
  }
  return true;
}

bool IsTranslationalDof(const kinematics::Model& model, int dof) {
  if (dof < 6) return dof >= 3;
  return model.joint(dof - 6).type == kinematics::JointType::kPrismatic;
}

bool ComputeUncertainty(const kinematics::Model& model,
                        const Observations& observations,
                        const FitOptions& options,
                        const WindowOptions& window_options,
                        const FitResult& result,
                        const std::vector<double>& times,
                        const UncertaintyOptions& uncertainty_options,
                        Uncertainty* uncertainty,
                        std::string* error) {
  const auto start = Clock::now();
  if (!uncertainty_options.IsValid(error)) return false;
  std::vector<FitPiece> pieces;
  if (!SplitFit(observations, window_options, result, &pieces, error)) {
    *error = "the uncertainty " + *error;
    return false;
  }
  *uncertainty = Uncertainty();
  uncertainty->times = times;
  uncertainty->sigma = Eigen::MatrixXd::Zero(times.size(), model.num_dofs());
  std::vector<std::pair<double, double>> blends;
  if (auto blended = std::dynamic_pointer_cast<const BlendedTrajectory>(result.trajectory)) blends = blended->blends();
  const int n = static_cast<int>(pieces.size());
  for (int w = 0; w < n; ++w) {
    // The window's weight in the blend at each time (1 where it is alone, 0 outside it).
    std::vector<double> window_times;
    std::vector<int> rows;
    std::vector<double> weights;
    for (size_t i = 0; i < times.size(); ++i) {
      const double t = times[i];
      const double weight = WindowWeight(blends, w, t);
      if (weight <= 0) continue;
      window_times.push_back(t);
      rows.push_back(static_cast<int>(i));
      weights.push_back(weight);
    }
    Eigen::MatrixXd sigma;
    double residual_sigma = 0, trace = 0;
    if (!WindowSigma(model, pieces[w], options, result.term_parameters, uncertainty_options.data_weights, window_times,
                     &sigma,
                     &residual_sigma, &trace, error)) {
      if (n > 1) *error = "window " + std::to_string(w + 1) + ": " + *error;
      return false;
    }
    for (size_t j = 0; j < rows.size(); ++j) uncertainty->sigma.row(rows[j]) += weights[j] * sigma.row(j);
    uncertainty->residual_sigma_m.push_back(residual_sigma);
    uncertainty->effective_parameters.push_back(trace);
  }
  for (int dof = 0; dof < model.num_dofs(); ++dof) {
    const double threshold =
        IsTranslationalDof(model, dof) ? uncertainty_options.threshold_m : uncertainty_options.threshold_rad;
    for (int i = 0; i < static_cast<int>(times.size()); ++i) {
      if (uncertainty->sigma(i, dof) <= threshold) continue;
      const bool extends = !uncertainty->above_threshold.empty() && uncertainty->above_threshold.back().dof == dof &&
                           uncertainty->above_threshold.back().last_sample == i - 1;
      if (!extends) uncertainty->above_threshold.push_back({dof, i, i, 0});
      UncertainSpan& span = uncertainty->above_threshold.back();
      span.last_sample = i;
      span.max_sigma = std::max(span.max_sigma, uncertainty->sigma(i, dof));
    }
  }
  uncertainty->seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return true;
}

}  // namespace wavefit::core
