#pragma once

// Per-DOF standard deviation of a batch fit's trajectory from the Gauss-Newton covariance of
// its coefficients,
//
//   Sigma = s^2 H^-1,   H = J_d^T J_d + F + lambda Omega   (core/analysis/linearized_fit.h),
//   s^2 = RSS / (n - tr A),   tr A = tr(H^-1 J_d^T J_d),
//
// propagated through the basis: sigma_q(t) = s sqrt(phi(t)^T (H^-1)_dd phi(t)) for DOF d, phi(t)
// the basis functions nonzero at t and (H^-1)_dd the block of d's coefficients. Both need H^-1
// only on the pattern of H (functions whose supports overlap), which the selected inversion of
// its sparse LDL^T factor gives exactly (core/analysis/internal/selected_inverse.h). This is the
// posterior of the Bayesian reading of eq. (5): the prior carries the uncertainty where no
// marker sees a DOF (occlusions, dropouts), so sigma grows there. Windows of a long clip are
// linearised one by one and their sigma blended with the trajectory's weights. Units: rad for
// the base rotation and revolute joints, m for the base position and prismatic joints.

#include <cstdint>
#include <string>
#include <vector>

#include "core/analysis/linearized_fit.h"
#include "core/fit/fit.h"
#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "core/fit/windowed_fit.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct UncertaintyOptions {
  /// Rotational DOFs whose sigma exceeds this, rad (5 deg), are listed.
  double threshold_rad = 5.0 * 3.14159265358979323846 / 180.0;
  double threshold_m = 0.02;  ///< The same for translational DOFs, m.
  /// The weights of the linearisation's data part (core/analysis/linearized_fit.h): the fit's own, the
  /// problem whose solution the fit is (the loss on the raw residuals, one block per observation,
  /// is slower for the same coverage: tools/bench/README.md).
  DataWeights data_weights = DataWeights::kFit;

  bool IsValid(std::string* error) const;
};

/// A run of consecutive output samples of one DOF whose sigma is above its threshold.
struct UncertainSpan {
  int dof = 0;
  int first_sample = 0;  ///< Indices into the times, inclusive.
  int last_sample = 0;
  double max_sigma = 0;  ///< rad or m
};

struct Uncertainty {
  std::vector<double> times;  ///< s
  Eigen::MatrixXd sigma;      ///< times x DOFs, rad or m
  /// Per window: the residual standard deviation s (per coordinate, m) and tr A.
  std::vector<double> residual_sigma_m;
  std::vector<double> effective_parameters;
  std::vector<UncertainSpan> above_threshold;
  double seconds = 0;
};

/// Whether DOF `dof` of `model` is translational (the base position, prismatic joints).
bool IsTranslationalDof(const kinematics::Model& model, int dof);

/// sigma at `times` (s, inside the clip) for the batch fit `result` of `observations` (made by
/// FitTrajectoryWindowed with `options` and `window_options`). @returns false with a one-line
/// error for a sequential fit or a failed linearisation or factorisation.
bool ComputeUncertainty(const kinematics::Model& model,
                        const Observations& observations,
                        const FitOptions& options,
                        const WindowOptions& window_options,
                        const FitResult& result,
                        const std::vector<double>& times,
                        const UncertaintyOptions& uncertainty_options,
                        Uncertainty* uncertainty,
                        std::string* error);

}  // namespace wavefit::core
