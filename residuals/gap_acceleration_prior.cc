#include "residuals/gap_acceleration_prior.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace wavefit::residuals {

std::unique_ptr<ceres::CostFunction> GapAccelerationPrior::Create(const FrameBasis& second_derivatives,
                                                                  int chain,
                                                                  const std::vector<double>& weights,
                                                                  CoefficientLayout* layout,
                                                                  std::vector<double*>* parameter_blocks) {
  std::unique_ptr<GapAccelerationPrior> cost(new GapAccelerationPrior());
  cost->width_ = layout->chain_size(chain);
  CHECK_EQ(static_cast<int>(weights.size()), cost->width_) << "one weight per chain DOF";
  for (double w : weights) {
    CHECK(w >= 0 && std::isfinite(w)) << "gap prior weights must be finite and >= 0";
    cost->sqrt_weights_.push_back(std::sqrt(w));
  }
  cost->values_ = second_derivatives.values;
  cost->set_num_residuals(cost->width_);
  parameter_blocks->clear();
  for (int function : second_derivatives.functions) {
    cost->mutable_parameter_block_sizes()->push_back(cost->width_);
    parameter_blocks->push_back(layout->block(function, chain));
  }
  return cost;
}

bool GapAccelerationPrior::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  for (int p = 0; p < width_; ++p) {
    double acceleration = 0;
    for (size_t b = 0; b < values_.size(); ++b) acceleration += values_[b] * parameters[b][p];
    residuals[p] = sqrt_weights_[p] * acceleration;
  }
  if (jacobians == nullptr) return true;
  for (size_t b = 0; b < values_.size(); ++b) {
    if (jacobians[b] == nullptr) continue;
    std::fill(jacobians[b], jacobians[b] + width_ * width_, 0.0);
    for (int p = 0; p < width_; ++p) jacobians[b][p * width_ + p] = sqrt_weights_[p] * values_[b];
  }
  return true;
}

bool GapAccelerationPriorOptions::IsValid(std::string* error) const {
  std::ostringstream message;
  if (!(weight > 0) || !std::isfinite(weight)) {
    message << "weight must be finite and > 0, got " << weight;
  } else if (!(min_gap_s >= 0) || !std::isfinite(min_gap_s)) {
    message << "min_gap_s must be finite and >= 0, got " << min_gap_s;
  } else {
    return true;
  }
  *error = message.str();
  return false;
}

int GapAccelerationPriorTerm::AddTo(const TermContext& context) const {
  const kinematics::Model& model = *context.model;
  const Observations& observations = *context.observations;
  const int frames = observations.num_frames();
  const std::vector<std::vector<bool>> observed = ObservedDofs(model, observations);
  // Per frame and DOF, whether it lies in a gap long enough and closed at both ends.
  std::vector<std::vector<bool>> in_gap(frames, std::vector<bool>(model.num_dofs(), false));
  const double min_frames = options_.min_gap_s * observations.rate;
  bool any = false;
  for (int dof = 0; dof < model.num_dofs(); ++dof) {
    for (int k = 0; k < frames;) {
      if (observed[k][dof]) {
        ++k;
        continue;
      }
      int end = k;
      while (end < frames && !observed[end][dof]) ++end;
      if (k > 0 && end < frames && end - k >= min_frames) {
        for (int f = k; f < end; ++f) in_gap[f][dof] = true;
        any = true;
      }
      k = end;
    }
  }
  if (!any) return 0;
  const double scale = 1.0 / (context.duration * context.duration);  // d^2/dt^2 = (1/T^2) d^2/ds^2
  int added = 0;
  FrameBasis values;
  std::vector<double*> blocks;
  std::vector<double> weights;
  for (int k = 0; k < frames; ++k) {
    bool evaluated = false;
    for (int c = 0; c < context.layout->num_chains(); ++c) {
      const std::vector<int>& dofs = context.layout->chain_dofs(c);
      weights.assign(dofs.size(), 0.0);
      bool chain_in_gap = false;
      for (size_t p = 0; p < dofs.size(); ++p) {
        if (in_gap[k][dofs[p]]) weights[p] = options_.weight, chain_in_gap = true;
      }
      if (!chain_in_gap) continue;
      if (!evaluated) {
        context.basis->EvaluateNonzero(context.frame_s[k], 2, &values.functions, &values.values);
        for (double& v : values.values) v *= scale;
        evaluated = true;
      }
      auto cost = GapAccelerationPrior::Create(values, c, weights, context.layout, &blocks);
      context.problem->AddResidualBlock(cost.release(), nullptr, blocks);
      ++added;
    }
  }
  return added;
}

}  // namespace wavefit::residuals
