#pragma once

// JointTrackingResidual: the DOFs of one kinematic chain held near target values at frame k,
//
//   e_k,p = sqrt(w_p) (q_p(t_k) - q*_p(t_k)),   q_p(t_k) = sum_a phi_a(s_k) c_a,p,
//
// linear in the coefficients. p runs over the chain's DOFs (CoefficientLayout::chain), w_p >= 0
// per DOF (0: free). Units: the DOF's (rad, m); w relative to the marker residuals (weight 1 per
// marker and frame, metres), so w = 1 weighs 1 rad like 1 m. Residuals: the chain's size;
// blocks: (function, chain) of the layout for each function nonzero at t_k, each chain-sized.
//
// JointTrackingTerm adds one such residual per frame and chain with a nonzero weight: how a
// second fit keeps the style (the joint angles) of a first one while other terms move it.

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "residuals/residual_term.h"

namespace wavefit::residuals {

class JointTrackingResidual : public ceres::CostFunction {
 public:
  /// @param values phi_a(s_k) of the functions whose blocks are passed, in order.
  /// @param target q*_p of the chain's DOFs; @param weight w_p of the same DOFs.
  static std::unique_ptr<ceres::CostFunction> Create(const std::vector<double>& values,
                                                     const Eigen::VectorXd& target,
                                                     const Eigen::VectorXd& weight);

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

 private:
  JointTrackingResidual(const std::vector<double>& values,
                        const Eigen::VectorXd& target,
                        const Eigen::VectorXd& weight);

  std::vector<double> values_;
  Eigen::VectorXd target_;
  Eigen::VectorXd sqrt_weight_;
};

struct JointTrackingOptions {
  /// q* at every frame of the fit's observations: frames x model DOFs (rad, m).
  Eigen::MatrixXd targets;
  /// w per DOF (size model DOFs), >= 0; 0: the DOF is left free.
  Eigen::VectorXd weights;

  bool IsValid(std::string* error) const;
};

class JointTrackingTerm : public ResidualTerm {
 public:
  explicit JointTrackingTerm(JointTrackingOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "joint_tracking"; }
  /// @pre options().targets has the observations' frames and the model's DOFs (checked).
  int AddTo(const TermContext& context) const override;
  const JointTrackingOptions& options() const { return options_; }

 private:
  JointTrackingOptions options_;
};

}  // namespace wavefit::residuals
