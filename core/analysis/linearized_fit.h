#pragma once

// The Gauss-Newton model of a batch fit at its solution, on the fit's own (final) basis:
//
//   H(lambda) = J_d^T J_d + F + lambda Omega,   g(lambda) = J_d^T r_d + g_F + lambda Omega c,
//
// J_d, r_d the marker residuals, F / g_F the fixed part (the velocity prior and the residual
// terms), Omega the smoothness prior of paper eq. (4) at lambda = 1 and c the coefficients. It
// is what the automatic smoothing weight (core/analysis/auto_lambda.h) and the uncertainty
// (core/analysis/uncertainty.h) are computed from. Coefficients are in the basis the fit is solved in
// (the lifted one when complete levels are lifted), ordered function-major: index
// a * num_dofs + slot, and slot_dof maps a slot to its DOF.
//
// A windowed fit is linearised window by window (SplitFit): each window is a fit of its own
// slice of the observations.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "basis/multiresolution_basis.h"
#include "core/fit/fit.h"
#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "core/fit/trajectory.h"
#include "core/fit/windowed_fit.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct LinearizedFit {
  basis::MultiresolutionBasis basis{3, 3, 3};  ///< The solve basis.
  int num_dofs = 0;
  std::vector<int> slot_dof;  ///< DOF of each position within a function's coefficients.
  Eigen::VectorXd c;          ///< The coefficients, num_active * num_dofs.
  Eigen::SparseMatrix<double> data_hessian;   ///< J_d^T J_d
  Eigen::VectorXd data_gradient;              ///< J_d^T r_d
  Eigen::SparseMatrix<double> fixed_hessian;  ///< F
  Eigen::VectorXd fixed_gradient;             ///< g_F
  Eigen::SparseMatrix<double> omega;          ///< Omega (the prior at lambda = 1)
  int num_data = 0;  ///< Scalar marker measurements: 3 x visible observations.
  /// The observations' weights in the data part (observations.list order; DataWeights), or
  /// empty when the robust loss is applied to the raw residuals.
  std::vector<double> weights;
  /// With folds given to LinearizeFit, per fold: J_f^T J_f, J_f^T r_f and |r_f|^2 of its
  /// observations (the fold's share of the data part).
  struct Fold {
    Eigen::SparseMatrix<double> hessian;
    Eigen::VectorXd gradient;
    double squared_residual = 0;
  };
  std::vector<Fold> folds;
  double start_time = 0;  ///< s, of the basis' normalised time 0.
  double duration = 1;    ///< s

  /// The problem the parts were evaluated on (for Cost).
  struct Problem;
  std::shared_ptr<Problem> problem;

  int num_coefficients() const { return static_cast<int>(c.size()); }
  /// Ceres' cost of the fit's problem (1/2 the sum of squares, the robust loss applied) at
  /// coefficients x (same order as c) with the prior at `lambda`: the exact cost, not the
  /// quadratic model's. Evaluates the problem LinearizeFit built, so its model, observations
  /// and trajectory must still be alive. @pre made by LinearizeFit.
  double Cost(const Eigen::VectorXd& x, double lambda) const;
  /// H(lambda).
  Eigen::SparseMatrix<double> Hessian(double lambda) const;
  /// g(lambda).
  Eigen::VectorXd Gradient(double lambda) const;
  /// The trajectory of coefficients x (same order as c).
  BasisTrajectory TrajectoryOf(const Eigen::VectorXd& x, const std::vector<std::string>& dof_names) const;
};

/// How the data part weighs the observations under a robust marker loss.
enum class DataWeights {
  /// The fit's own: where it applies the loss by reweighting (the default Cauchy loss on
  /// compressed frames, core/fit/internal/robust_weights.h), each observation's weight from its
  /// residual at the fit with the clip's noise, as the fit's rounds compute them, so that the
  /// problem is the one the fit solved and its Gauss-Newton step at the fit's own lambda is
  /// small. Not exactly zero: the fit's last solve used the weights from before it, and in frames
  /// it does not resolve it keeps the per-frame IK's weights where they are higher, which would
  /// need the IK here. Otherwise as kRawLoss.
  kFit,
  /// The loss's reweighting at its fixed scale (RobustLossOptions::scale_m, 20 mm by default:
  /// weights near 1 but for gross errors) on compressed frames: the Gauss-Newton model of
  /// kRawLoss without Ceres' second-order correction, at the compressed frames' speed.
  kLossScale,
  /// Ceres' loss at scale_m on one residual block per observation (as a fit without
  /// reweighting).
  kRawLoss,
};

/// Linearises the fit `trajectory` (of the batch method `options` describe) at its
/// coefficients over `observations`. `folds` (may be null): sets of indices into
/// observations.list whose parts are also wanted (the marker residuals are then not compressed
/// per frame, and the loss is applied to them as kRawLoss). @returns false with a one-line
/// error when the problem's blocks cannot be matched to the coefficients.
bool LinearizeFit(const kinematics::Model& model,
                  const Observations& observations,
                  const FitOptions& options,
                  const BasisTrajectory& trajectory,
                  const std::map<std::string, std::vector<double>>& term_parameters,
                  LinearizedFit* linearized,
                  std::string* error,
                  const std::vector<std::vector<int>>* folds = nullptr,
                  DataWeights data_weights = DataWeights::kFit);

/// One window of a fit: its observations (renumbered from 0) and its basis trajectory.
struct FitPiece {
  Observations observations;
  std::shared_ptr<const BasisTrajectory> trajectory;
};

/// The windows of a batch fit made by FitTrajectoryWindowed with `window_options` (one piece for
/// a fit of one window). @returns false with an error for a fit that is not over a basis (the
/// sequential method) or whose windows do not match the plan.
bool SplitFit(const Observations& observations,
              const WindowOptions& window_options,
              const FitResult& result,
              std::vector<FitPiece>* pieces,
              std::string* error);

/// The Hutchinson probes shared by the trace estimates: `count` seeded Rademacher vectors of
/// `size` entries (columns).
Eigen::MatrixXd RademacherProbes(int size, int count, uint32_t seed);

}  // namespace wavefit::core
