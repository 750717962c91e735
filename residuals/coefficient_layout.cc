#include "residuals/coefficient_layout.h"

#include <glog/logging.h>

namespace wavefit::residuals {

CoefficientLayout::CoefficientLayout(int num_functions, const std::vector<std::vector<int>>& chains)
    : num_functions_(num_functions), chains_(chains) {
  for (const auto& chain : chains_) num_dofs_ += static_cast<int>(chain.size());
  storage_index_.assign(num_dofs_, -1);
  int offset = 0;
  for (const auto& chain : chains_) {
    chain_offset_.push_back(offset);
    for (int dof : chain) {
      CHECK(dof >= 0 && dof < num_dofs_ && storage_index_[dof] == -1)
          << "chains must partition the DOFs; bad or repeated DOF " << dof;
      storage_index_[dof] = offset++;
    }
  }
  storage_.assign(static_cast<size_t>(num_functions_) * num_dofs_, 0.0);
}

Eigen::MatrixXd CoefficientLayout::ToMatrix() const {
  Eigen::MatrixXd coefficients(num_functions_, num_dofs_);
  for (int a = 0; a < num_functions_; ++a) {
    for (int dof = 0; dof < num_dofs_; ++dof) {
      coefficients(a, dof) = storage_[a * num_dofs_ + storage_index_[dof]];
    }
  }
  return coefficients;
}

void CoefficientLayout::FromMatrix(const Eigen::MatrixXd& coefficients) {
  CHECK_EQ(coefficients.rows(), num_functions_);
  CHECK_EQ(coefficients.cols(), num_dofs_);
  for (int a = 0; a < num_functions_; ++a) {
    for (int dof = 0; dof < num_dofs_; ++dof) {
      storage_[a * num_dofs_ + storage_index_[dof]] = coefficients(a, dof);
    }
  }
}

void CoefficientLayout::Combine(const std::vector<int>& functions,
                                const std::vector<double>& values,
                                Eigen::VectorXd* q) const {
  q->setZero(num_dofs_);
  Eigen::VectorXd segment = Eigen::VectorXd::Zero(num_dofs_);
  for (size_t i = 0; i < functions.size(); ++i) {
    segment += values[i] *
               Eigen::Map<const Eigen::VectorXd>(storage_.data() + functions[i] * num_dofs_, num_dofs_);
  }
  for (int dof = 0; dof < num_dofs_; ++dof) (*q)[dof] = segment[storage_index_[dof]];
}

}  // namespace wavefit::residuals
