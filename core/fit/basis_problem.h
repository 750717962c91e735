#pragma once

// BasisProblem: paper eq. (5) over the coefficients of one fixed basis, as a ceres::Problem,
//
//   min_c 1/2 sum_k sum_j |w_j (h_j(f(t_k)) - y*_j(t_k))|^2 + lambda/2 c^T Omega c + terms,
//   f(t) = sum_a c_a phi_a(s),
//
// in the spirit of ceres::Problem: the caller adds what the cost is made of, then solves.
//
//   BasisProblem problem(model, observations, basis, initial_coefficients, options);
//   problem.AddObservations();
//   problem.AddSmoothnessPrior(3, 1e-11);
//   problem.AddTerm(JointSoftLimitTerm(JointSoftLimitOptions{}));
//   SolveSummary summary;
//   problem.Solve(solver_options, &summary);
//   Eigen::MatrixXd coefficients = problem.coefficients();
//
// It owns the coefficient layout (the Ceres parameter blocks, residuals/coefficient_layout.h),
// the per-frame kinematics cache (the problem's EvaluationCallback: forward kinematics once per
// frame and evaluation point, shared by every residual of the frame) and the ceres::Problem.
// With BasisProblemOptions::lift_complete_levels the coefficients are solved in the equivalent
// lifted basis (basis/lifting.h) and converted back; terms then see the lifted basis.
// The adaptive loop (core/fit/adaptive_fit.h) builds one BasisProblem per round.

#include <ceres/problem.h>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

#include "basis/multiresolution_basis.h"
#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "core/fit/trajectory.h"
#include "kinematics/model.h"
#include "residuals/residual_term.h"

namespace wavefit::core {

struct BasisProblemOptions {
  BlockLayout block_layout = BlockLayout::kChain;
  /// Marker residuals compressed per frame (residuals/frame_residual.h); only with the chain
  /// layout and no marker loss, else one MarkerResidual per observation.
  bool compress_frames = true;
  /// With compression: consecutive frames sharing their nonzero basis functions in one residual
  /// block per chain (the same J and r, fewer blocks for Ceres); off, one block per frame, the
  /// row order of the paper's Jacobian figures.
  bool group_frames = true;
  RobustLossOptions marker_loss;
  bool lift_complete_levels = true;
  /// Of the per-frame kinematics and compression; Ceres itself runs on one thread, so that the
  /// solution does not depend on the count.
  int num_threads = 1;
};

struct SolveSummary {
  double initial_cost = 0;  ///< Ceres' cost at the start.
  double cost = 0;  ///< Ceres' final cost (1/2 sum of squares, every residual).
  int iterations = 0;
  double seconds = 0;
  std::string termination;  ///< CONVERGENCE, NO_CONVERGENCE, ...
};

class BasisProblem {
 public:
  /// @param coefficients the start, basis.num_active() x model.num_dofs().
  /// @param parameters the store of the terms' own parameter blocks (kept across problems by
  ///   the caller); nullptr: the problem keeps its own. Everything passed by reference or
  ///   pointer must outlive the problem.
  BasisProblem(const kinematics::Model& model,
               const Observations& observations,
               const basis::MultiresolutionBasis& basis,
               const Eigen::MatrixXd& coefficients,
               const BasisProblemOptions& options,
               residuals::TermParameters* parameters = nullptr);
  ~BasisProblem();
  BasisProblem(const BasisProblem&) = delete;
  BasisProblem& operator=(const BasisProblem&) = delete;

  /// One residual per visible observation (compressed per frame and chain when the options
  /// allow). @returns the residual blocks added.
  int AddObservations();
  /// lambda/2 * rate * int |d^order q/dt^order|^2 dt in physical time (per frame, so the weight
  /// means the same for any clip length and rate), exactly by Gauss quadrature. lambda <= 0
  /// adds nothing. @returns the residual blocks added.
  int AddSmoothnessPrior(int order, double lambda);
  /// @returns what the term's AddTo returns.
  int AddTerm(const residuals::ResidualTerm& term);

  /// Solves from the current coefficients (on one Ceres thread, whatever the solver's say).
  void Solve(const ceres::Solver::Options& solver, SolveSummary* summary);

  /// The coefficients in the basis given (converted back when lifted).
  Eigen::MatrixXd coefficients() const;
  BasisTrajectory trajectory() const;
  /// Ceres' Jacobian at the current coefficients: rows as the residual blocks were added,
  /// columns the parameter blocks in Ceres' order.
  Eigen::SparseMatrix<double, Eigen::RowMajor> Jacobian();

  /// The basis the coefficients are solved in (the lifted one when lifting).
  const basis::MultiresolutionBasis& solve_basis() const;
  const residuals::TermParameters& parameters() const;
  ceres::Problem* mutable_problem();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wavefit::core
