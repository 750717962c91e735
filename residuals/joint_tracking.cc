#include "residuals/joint_tracking.h"

#include <cmath>

namespace wavefit::residuals {

std::unique_ptr<ceres::CostFunction> JointTrackingResidual::Create(const std::vector<double>& values,
                                                                   const Eigen::VectorXd& target,
                                                                   const Eigen::VectorXd& weight) {
  return std::unique_ptr<ceres::CostFunction>(new JointTrackingResidual(values, target, weight));
}

JointTrackingResidual::JointTrackingResidual(const std::vector<double>& values,
                                             const Eigen::VectorXd& target,
                                             const Eigen::VectorXd& weight)
    : values_(values), target_(target), sqrt_weight_(weight.cwiseMax(0.0).cwiseSqrt()) {
  const int width = static_cast<int>(target_.size());
  set_num_residuals(width);
  for (size_t a = 0; a < values_.size(); ++a) mutable_parameter_block_sizes()->push_back(width);
}

bool JointTrackingResidual::Evaluate(double const* const* parameters,
                                     double* residuals,
                                     double** jacobians) const {
  const int width = static_cast<int>(target_.size());
  for (int p = 0; p < width; ++p) {
    double q = 0;
    for (size_t a = 0; a < values_.size(); ++a) q += values_[a] * parameters[a][p];
    residuals[p] = sqrt_weight_[p] * (q - target_[p]);
  }
  if (jacobians == nullptr) return true;
  for (size_t a = 0; a < values_.size(); ++a) {
    if (jacobians[a] == nullptr) continue;
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[a], width, width);
    J.setZero();
    J.diagonal() = values_[a] * sqrt_weight_;
  }
  return true;
}

bool JointTrackingOptions::IsValid(std::string* error) const {
  if (targets.cols() != weights.size()) {
    *error = "targets have " + std::to_string(targets.cols()) + " DOFs, weights " + std::to_string(weights.size());
    return false;
  }
  if (!targets.allFinite()) return *error = "targets must be finite", false;
  if (!weights.allFinite() || (weights.array() < 0).any()) return *error = "weights must be finite and >= 0", false;
  return true;
}

int JointTrackingTerm::AddTo(const TermContext& context) const {
  const int frames = context.kinematics->num_frames();
  if (options_.targets.rows() != frames || options_.weights.size() != context.layout->num_dofs()) return 0;
  int added = 0;
  std::vector<double*> blocks;
  for (int c = 0; c < context.layout->num_chains(); ++c) {
    const std::vector<int>& dofs = context.layout->chain_dofs(c);
    Eigen::VectorXd weight(dofs.size());
    for (size_t i = 0; i < dofs.size(); ++i) weight[i] = options_.weights[dofs[i]];
    if (!(weight.maxCoeff() > 0)) continue;
    for (int k = 0; k < frames; ++k) {
      const FrameBasis& basis = context.kinematics->basis(k);
      Eigen::VectorXd target(dofs.size());
      for (size_t i = 0; i < dofs.size(); ++i) target[i] = options_.targets(k, dofs[i]);
      blocks.clear();
      for (int function : basis.functions) blocks.push_back(context.layout->block(function, c));
      context.problem->AddResidualBlock(JointTrackingResidual::Create(basis.values, target, weight).release(),
                                        nullptr,
                                        blocks);
      ++added;
    }
  }
  return added;
}

}  // namespace wavefit::residuals
