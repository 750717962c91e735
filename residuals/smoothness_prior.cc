#include "residuals/smoothness_prior.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>

#include "basis/quadrature.h"


namespace wavefit::residuals {

std::vector<QuadratureNode> SmoothnessQuadrature(const basis::MultiresolutionBasis& basis,
                                                 int derivative) {
  const int finest = basis.finest_level();
  const int points = std::max(1, basis.degree() - derivative + 1);
  std::vector<double> nodes, weights;
  basis::GaussLegendre(points, &nodes, &weights);  // on [-1, 1]
  const int intervals = 1 << finest;
  std::vector<QuadratureNode> quadrature;
  quadrature.reserve(static_cast<size_t>(intervals) * points);
  for (int e = 0; e < intervals; ++e) {
    const double a = static_cast<double>(e) / intervals, h = 1.0 / intervals;
    for (int g = 0; g < points; ++g) {
      QuadratureNode node;
      node.s = a + 0.5 * h * (1 + nodes[g]);
      node.weight = 0.5 * h * weights[g];
      basis.EvaluateNonzero(node.s, derivative, &node.derivatives.functions, &node.derivatives.values);
      quadrature.push_back(std::move(node));
    }
  }
  return quadrature;
}

SmoothnessPrior::SmoothnessPrior(std::vector<double> scaled_derivatives, int width)
    : scaled_derivatives_(std::move(scaled_derivatives)), width_(width) {
  set_num_residuals(width);
  mutable_parameter_block_sizes()->assign(scaled_derivatives_.size(), width);
}

std::unique_ptr<ceres::CostFunction> SmoothnessPrior::Create(const QuadratureNode& node,
                                                             double lambda,
                                                             int chain,
                                                             CoefficientLayout* layout,
                                                             std::vector<double*>* parameter_blocks) {
  CHECK_GE(lambda, 0.0);
  const double scale = std::sqrt(lambda * node.weight);
  std::vector<double> scaled;
  parameter_blocks->clear();
  for (size_t i = 0; i < node.derivatives.functions.size(); ++i) {
    scaled.push_back(scale * node.derivatives.values[i]);
    parameter_blocks->push_back(layout->block(node.derivatives.functions[i], chain));
  }
  return std::unique_ptr<ceres::CostFunction>(
      new SmoothnessPrior(std::move(scaled), layout->chain_size(chain)));
}

bool SmoothnessPrior::Evaluate(double const* const* parameters,
                               double* residuals,
                               double** jacobians) const {
  std::fill(residuals, residuals + width_, 0.0);
  for (size_t b = 0; b < scaled_derivatives_.size(); ++b) {
    for (int p = 0; p < width_; ++p) residuals[p] += scaled_derivatives_[b] * parameters[b][p];
  }
  if (jacobians == nullptr) return true;
  for (size_t b = 0; b < scaled_derivatives_.size(); ++b) {
    if (jacobians[b] == nullptr) continue;
    std::fill(jacobians[b], jacobians[b] + width_ * width_, 0.0);
    for (int p = 0; p < width_; ++p) jacobians[b][p * width_ + p] = scaled_derivatives_[b];
  }
  return true;
}

}  // namespace wavefit::residuals
