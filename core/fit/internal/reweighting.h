#pragma once

// The robust weights of the adaptive loop's rounds (core/fit/adaptive_fit.cc) when its loss is
// applied by reweighting (robust_weights.h): the solves see `solved()`, and the refinement,
// stall, stop and best-round rules judge `judged()`, the observations the loss has not
// discounted. Without reweighting both are the observations.

#include <Eigen/Core>
#include <vector>

#include "basis/multiresolution_basis.h"
#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core::internal {

class Reweighting {
 public:
  /// Everything passed by reference must outlive the object. `start_poses` (frames x DOFs, or
  /// frames x 6 from the rigid start, joints at zero) give the weights that hold where a round
  /// does not resolve a frame yet.
  Reweighting(const kinematics::Model& model,
              const Observations& observations,
              const FitOptions& options,
              const Eigen::MatrixXd& start_poses,
              double tolerance_m);

  /// The first weights, from the start poses projected onto a coarse level (see the .cc).
  void Start(const basis::MultiresolutionBasis& basis,
             const Eigen::MatrixXd& coefficients,
             const std::vector<double>& frame_s,
             const Eigen::MatrixXd& start_poses);

  /// The weights at the trajectory of `coefficients` over `basis`.
  void Update(const basis::MultiresolutionBasis& basis, const Eigen::MatrixXd& coefficients);

  const Observations& solved() const { return enabled_ ? weighted_ : observations_; }
  const Observations& judged() const { return enabled_ ? inliers_ : observations_; }

 private:
  const kinematics::Model& model_;
  const Observations& observations_;
  const FitOptions& options_;
  const bool enabled_;
  const double tolerance_m_;
  double noise_m_ = 0;
  std::vector<double> ik_weights_;  // from the start poses
  Observations weighted_, inliers_;
};

}  // namespace wavefit::core::internal
