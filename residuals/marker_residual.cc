#include "residuals/marker_residual.h"

#include <algorithm>

namespace wavefit::residuals {

MarkerResidual::MarkerResidual(const FrameKinematics* cache,
                               int frame,
                               int marker,
                               const Eigen::Vector3d& y_W)
    : cache_(cache), frame_(frame), marker_(marker), y_W_(y_W) {
  const kinematics::Model& model = cache->model();
  const CoefficientLayout& layout = cache->layout();
  weight_ = model.markers()[marker].weight;
  const std::vector<int>& dofs = model.marker_dofs(marker);
  for (int c = 0; c < layout.num_chains(); ++c) {
    ChainColumns entry{c, {}};
    bool touched = false;
    for (int dof : layout.chain_dofs(c)) {
      const auto it = std::lower_bound(dofs.begin(), dofs.end(), dof);
      const bool found = it != dofs.end() && *it == dof;
      entry.columns.push_back(found ? static_cast<int>(it - dofs.begin()) : -1);
      touched |= found;
    }
    if (touched) chains_.push_back(std::move(entry));
  }
  set_num_residuals(3);
  const FrameBasis& basis = cache->basis(frame);
  for (size_t i = 0; i < basis.functions.size(); ++i) {
    for (const ChainColumns& chain : chains_) {
      mutable_parameter_block_sizes()->push_back(layout.chain_size(chain.chain));
    }
  }
}

std::unique_ptr<ceres::CostFunction> MarkerResidual::Create(const FrameKinematics* cache,
                                                            CoefficientLayout* layout,
                                                            int frame,
                                                            int marker,
                                                            const Eigen::Vector3d& y_W,
                                                            std::vector<double*>* parameter_blocks) {
  std::unique_ptr<MarkerResidual> residual(new MarkerResidual(cache, frame, marker, y_W));
  parameter_blocks->clear();
  for (int function : cache->basis(frame).functions) {
    for (const ChainColumns& chain : residual->chains_) {
      parameter_blocks->push_back(layout->block(function, chain.chain));
    }
  }
  return residual;
}

bool MarkerResidual::Evaluate(double const* const* /*parameters*/,
                              double* residuals,
                              double** jacobians) const {
  // The parameters were copied into the layout by Ceres before PrepareForEvaluation; the
  // cache holds h_j(f(t_k)) and dh_j/dq for this point.
  const kinematics::ModelData& data = cache_->data(frame_);
  Eigen::Map<Eigen::Vector3d> e(residuals);
  e = weight_ * (data.p_WM[marker_] - y_W_);
  if (jacobians == nullptr) return true;
  const auto& J_pWM_q = data.J_pWM_q[marker_];
  const FrameBasis& basis = cache_->basis(frame_);
  int block = 0;
  for (size_t i = 0; i < basis.functions.size(); ++i) {
    const double scale = weight_ * basis.values[i];
    for (const ChainColumns& chain : chains_) {
      double* jacobian = jacobians[block++];
      if (jacobian == nullptr) continue;
      const int width = static_cast<int>(chain.columns.size());
      for (int p = 0; p < width; ++p) {
        const int column = chain.columns[p];
        for (int r = 0; r < 3; ++r) {
          jacobian[r * width + p] = column < 0 ? 0.0 : scale * J_pWM_q(r, column);
        }
      }
    }
  }
  return true;
}

}  // namespace wavefit::residuals
