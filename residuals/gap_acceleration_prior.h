#pragma once

// GapAccelerationPrior: an acceleration penalty on the DOFs no visible marker depends on, and
// GapAccelerationPriorTerm, the residual term (residuals/residual_term.h) that adds it over
// every such gap. At a frame time s inside a gap of DOF i (chain c, position p in the chain):
//
//   e_p = sqrt(w) q''_i(t) = sqrt(w) (1/T^2) sum_a phi''_a(s) c_(a,c)[p],
//
// and e_p = 0 for the chain's DOFs not in a gap at that frame. T is the clip's duration. Over a
// long dropout the data leave the shape to the smoothness prior (paper eq. 4, jerk by default),
// which carries the accelerations at the gap's ends into it; this term makes the bridge the
// smoothest in acceleration instead (close to the cubic through the ends' positions and
// velocities), only where the data say nothing. Units: rad/s^2 (m/s^2); w per frame, relative
// to the marker residuals in metres. The residual is linear; parameter blocks: (a, c) for the
// active functions nonzero at s.

#include <ceres/cost_function.h>

#include <memory>
#include <string>
#include <vector>

#include "residuals/coefficient_layout.h"
#include "residuals/frame_kinematics.h"
#include "residuals/observations.h"
#include "residuals/residual_term.h"

namespace wavefit::residuals {

class GapAccelerationPrior : public ceres::CostFunction {
 public:
  /// @param second_derivatives the active functions nonzero at the sample and their second
  ///        derivatives in physical time (phi''_a(s) / T^2).
  /// @param weights w per chain DOF (0: not in a gap here), >= 0.
  static std::unique_ptr<ceres::CostFunction> Create(const FrameBasis& second_derivatives,
                                                     int chain,
                                                     const std::vector<double>& weights,
                                                     CoefficientLayout* layout,
                                                     std::vector<double*>* parameter_blocks);

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

 private:
  GapAccelerationPrior() = default;

  std::vector<double> values_;        // phi''_a / T^2 per block
  std::vector<double> sqrt_weights_;  // per chain DOF
  int width_ = 0;
};

struct GapAccelerationPriorOptions {
  double weight = 1e-5;    ///< w per frame, > 0.
  double min_gap_s = 0.5;  ///< Shorter gaps are left to the smoothness prior, s, >= 0.

  /// @returns false with `error` naming the field.
  bool IsValid(std::string* error) const;
};

/// GapAccelerationPrior at every frame of every gap of at least min_gap_s: a run of frames where
/// the DOF is unobserved (ObservedDofs false), not touching the clip's ends (there the weak velocity
/// prior holds the joint).
class GapAccelerationPriorTerm : public ResidualTerm {
 public:
  explicit GapAccelerationPriorTerm(const GapAccelerationPriorOptions& options) : options_(options) {}
  std::string name() const override { return "gap_acceleration_prior"; }
  int AddTo(const TermContext& context) const override;
  const GapAccelerationPriorOptions& options() const { return options_; }

 private:
  GapAccelerationPriorOptions options_;
};

}  // namespace wavefit::residuals
