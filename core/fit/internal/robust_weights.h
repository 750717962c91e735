#pragma once

// Iteratively reweighted least squares for the batch fit: a robust loss applied through
// per-observation weights on the compressed frames (residuals/frame_residual.h), which need the
// individual residuals only between solves. For the residual norm r of an observation under the
// current trajectory, the weight is the loss's derivative rho'(r^2): Cauchy 1 / (1 + r^2/c^2),
// Huber min(1, c / r). A solve with the weights fixed takes the Gauss-Newton step of the robust
// cost at the point the weights came from (without Ceres' second-order correction), and the
// rounds of the adaptive loop, each reweighted from the last, iterate it.
//
// Scale c per marker: the larger of `noise_factor` times the 3D noise RMS sqrt(3) sigma (sigma
// estimated from the capture, EstimateMarkerNoise) and `median_factor` times the marker's median
// residual norm. The second term keeps markers with systematic model error (soft tissue, a
// mis-scaled model: tens of mm on real captures) at weights near 1, so only samples far off
// their marker's own residual level count as outliers. Units: metres.

#include <vector>

#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core::internal {

/// Whether a fit with `options` applies its robust loss by reweighting compressed frames between
/// rounds (these weights) rather than as a Ceres loss on each marker residual.
bool AppliesLossByReweighting(const FitOptions& options);

struct RobustScale {
  double noise_factor = 4;
  double median_factor = 3;
};

/// The residual norm of every observation (observations.list order) at poses `q` (rows:
/// frames, columns: DOFs), m.
std::vector<double> ResidualNorms(const kinematics::Model& model,
                                  const Observations& observations,
                                  const Eigen::MatrixXd& q);

/// The IRLS weight of every observation from its residual norm (ResidualNorms). `loss.type`
/// kNone gives all ones.
std::vector<double> RobustWeights(const kinematics::Model& model,
                                  const Observations& observations,
                                  const std::vector<double>& norms,
                                  const RobustLossOptions& loss,
                                  double noise_m,
                                  const RobustScale& scale = RobustScale());

/// `observations` with each observation's weight set, and the observations whose weight is below
/// `inlier_weight` left out of `inliers` (the frames kept; what the refinement and stop rules
/// judge, so that wavelets are not added to follow outliers).
void ApplyWeights(const Observations& observations,
                  const std::vector<double>& weights,
                  double inlier_weight,
                  Observations* weighted,
                  Observations* inliers);

}  // namespace wavefit::core::internal
