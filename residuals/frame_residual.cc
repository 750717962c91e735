#include "residuals/frame_residual.h"

#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <thread>

namespace wavefit::residuals {

FrameCompression::FrameCompression(FrameKinematics* kinematics,
                                   std::vector<std::vector<FrameObservation>> observations)
    : kinematics_(kinematics), observations_(std::move(observations)) {
  const kinematics::Model& model = kinematics->model();
  const CoefficientLayout& layout = kinematics->layout();
  CHECK_EQ(static_cast<int>(observations_.size()), kinematics->num_frames());
  std::vector<int> chain_of_dof(model.num_dofs(), -1);
  for (int c = 0; c < layout.num_chains(); ++c) {
    for (int dof : layout.chain_dofs(c)) chain_of_dof[dof] = c;
  }
  CHECK_EQ(chain_of_dof[0], 0) << "the base must be chain 0";
  // The parent chain of a chain is the chain of the joint above its first joint.
  std::vector<int> parent(layout.num_chains(), -1);
  for (int c = 1; c < layout.num_chains(); ++c) {
    const int first = *std::min_element(layout.chain_dofs(c).begin(), layout.chain_dofs(c).end());
    CHECK_GE(first, 6) << "the base DOFs must form chain 0 alone";
    const int parent_body = model.joint(first - 6).parent_body;
    const int parent_joint = model.body(parent_body).joint;
    parent[c] = parent_joint < 0 ? 0 : chain_of_dof[model.joint(parent_joint).dof];
    CHECK_LT(parent[c], c) << "chains must be ordered parents first";
  }
  ancestors_.resize(layout.num_chains());
  for (int c = 0; c < layout.num_chains(); ++c) {
    for (int a = c; a >= 0; a = parent[a]) ancestors_[c].push_back(a);
    std::sort(ancestors_[c].begin(), ancestors_[c].end());
  }
  // Leaf chains first, the base last: no fill outside each DOF's path to the root.
  for (int c = layout.num_chains() - 1; c >= 0; --c) {
    for (int dof : layout.chain_dofs(c)) elimination_order_.push_back(dof);
  }
  frames_.resize(observations_.size());
}

void FrameCompression::PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) {
  kinematics_->PrepareForEvaluation(evaluate_jacobians, new_evaluation_point);
  // Each frame's compression writes only its own Frame: a fixed split of the frames over the
  // threads gives the same bytes for any thread count.
  const int n = static_cast<int>(frames_.size());
  const int threads = std::min(kinematics_->num_threads(), std::max(1, n / 16));
  if (threads <= 1) {
    for (int k = 0; k < n; ++k) Compress(k, evaluate_jacobians);
    return;
  }
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([this, n, t, threads, evaluate_jacobians] {
      for (int k = n * t / threads; k < n * (t + 1) / threads; ++k) Compress(k, evaluate_jacobians);
    });
  }
  for (std::thread& worker : workers) worker.join();
}

void FrameCompression::Compress(int k, bool with_jacobian) {
  const kinematics::Model& model = kinematics_->model();
  const kinematics::ModelData& data = kinematics_->data(k);
  Frame& frame = frames_[k];
  frame.squared_norm = 0;
  for (const FrameObservation& o : observations_[k]) {
    const double w = model.markers()[o.marker].weight * std::sqrt(o.weight);
    frame.squared_norm += w * w * (data.p_WM[o.marker] - o.y_W).squaredNorm();
  }
  if (!with_jacobian) return;
  const int n = model.num_dofs();
  std::vector<int> position(n);
  for (int i = 0; i < n; ++i) position[elimination_order_[i]] = i;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (const FrameObservation& o : observations_[k]) {
    const double w = model.markers()[o.marker].weight * std::sqrt(o.weight);
    const Eigen::Vector3d e = w * (data.p_WM[o.marker] - o.y_W);
    const auto& J = data.J_pWM_q[o.marker];
    const std::vector<int>& dofs = model.marker_dofs(o.marker);
    for (size_t a = 0; a < dofs.size(); ++a) {
      const int pa = position[dofs[a]];
      g[pa] += w * J.col(a).dot(e);
      for (size_t b = 0; b <= a; ++b) {
        const double h = w * w * J.col(a).dot(J.col(b));
        const int pb = position[dofs[b]];
        H(pa, pb) += h;
        if (a != b) H(pb, pa) += h;
      }
    }
  }
  H.diagonal().array() += 1e-12 * std::max(H.diagonal().maxCoeff(), 1.0);
  const Eigen::LLT<Eigen::MatrixXd> llt(H);
  const Eigen::MatrixXd L = llt.matrixL();
  const Eigen::VectorXd reduced = L.triangularView<Eigen::Lower>().solve(g);
  frame.rho = std::sqrt(std::max(0.0, frame.squared_norm - reduced.squaredNorm()));
  frame.R.resize(n, n);
  frame.reduced.resize(n);
  for (int i = 0; i < n; ++i) {
    frame.reduced[i] = reduced[position[i]];
    for (int j = 0; j < n; ++j) frame.R(i, j) = L(position[j], position[i]);  // R = L^T
  }
}

FrameResidual::FrameResidual(const FrameCompression* compression, std::vector<int> frames, int chain)
    : compression_(compression), frames_(std::move(frames)), chain_(chain), with_rho_(chain == 0) {
  const CoefficientLayout& layout = compression->kinematics().layout();
  CHECK(!frames_.empty());
  const std::vector<int>& functions = compression->kinematics().basis(frames_[0]).functions;
  for (int k : frames_) {
    CHECK(compression->kinematics().basis(k).functions == functions)
        << "the frames of one residual must share their nonzero functions";
  }
  set_num_residuals(static_cast<int>(frames_.size()) * layout.chain_size(chain) + (with_rho_ ? 1 : 0));
  for (size_t i = 0; i < functions.size(); ++i) {
    for (int c : compression->chain_path(chain)) {
      mutable_parameter_block_sizes()->push_back(layout.chain_size(c));
    }
  }
}

std::unique_ptr<ceres::CostFunction> FrameResidual::Create(const FrameCompression* compression,
                                                           CoefficientLayout* layout,
                                                           std::vector<int> frames,
                                                           int chain,
                                                           std::vector<double*>* parameter_blocks) {
  std::unique_ptr<FrameResidual> residual(new FrameResidual(compression, std::move(frames), chain));
  parameter_blocks->clear();
  for (int function : compression->kinematics().basis(residual->frames_[0]).functions) {
    for (int c : compression->chain_path(chain)) parameter_blocks->push_back(layout->block(function, c));
  }
  return residual;
}

bool FrameResidual::Evaluate(double const* const* /*parameters*/,
                             double* residuals,
                             double** jacobians) const {
  const CoefficientLayout& layout = compression_->kinematics().layout();
  const std::vector<int>& rows = layout.chain_dofs(chain_);
  const int chain_rows = static_cast<int>(rows.size());
  const int height = num_residuals();
  if (jacobians == nullptr) {
    // A trial point: only the cost counts, carried by rho alone.
    std::fill(residuals, residuals + height, 0.0);
    if (with_rho_) {
      double squared_norm = 0;
      for (int k : frames_) squared_norm += compression_->frame(k).squared_norm;
      residuals[height - 1] = std::sqrt(squared_norm);
    }
    return true;
  }
  double rho_squared = 0;
  for (size_t f = 0; f < frames_.size(); ++f) {
    const FrameCompression::Frame& frame = compression_->frame(frames_[f]);
    for (int p = 0; p < chain_rows; ++p) residuals[f * chain_rows + p] = frame.reduced[rows[p]];
    rho_squared += frame.rho * frame.rho;
  }
  // The frames' rho rows have zero Jacobians: one row carrying their root sum of squares keeps
  // the cost and adds nothing to J^T J.
  if (with_rho_) residuals[height - 1] = std::sqrt(rho_squared);
  const std::vector<int>& functions = compression_->kinematics().basis(frames_[0]).functions;
  int block = 0;
  for (size_t i = 0; i < functions.size(); ++i) {
    for (int c : compression_->chain_path(chain_)) {
      double* jacobian = jacobians[block++];
      if (jacobian == nullptr) continue;
      const std::vector<int>& cols = layout.chain_dofs(c);
      const int width = static_cast<int>(cols.size());
      for (size_t f = 0; f < frames_.size(); ++f) {
        const FrameCompression::Frame& frame = compression_->frame(frames_[f]);
        const double phi = compression_->kinematics().basis(frames_[f]).values[i];
        double* out = jacobian + f * chain_rows * width;
        for (int p = 0; p < chain_rows; ++p) {
          for (int q = 0; q < width; ++q) out[p * width + q] = phi * frame.R(rows[p], cols[q]);
        }
      }
      if (with_rho_) std::fill(jacobian + (height - 1) * width, jacobian + height * width, 0.0);
    }
  }
  return true;
}

}  // namespace wavefit::residuals
