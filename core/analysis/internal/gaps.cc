#include "core/analysis/internal/gaps.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/fit/frame_ik.h"
#include "kinematics/forward_kinematics.h"

namespace wavefit::core::internal {

std::vector<io::MarkerSpan> FindDropouts(const SampleGrid& grid, int min_frames) {
  std::vector<io::MarkerSpan> dropouts;
  for (int j = 0; j < grid.markers; ++j) {
    std::vector<bool> visible(grid.frames);
    for (int k = 0; k < grid.frames; ++k) visible[k] = grid.visible(k, j);
    for (const io::MarkerSpan& run : io::MissingRuns(visible, j, min_frames)) dropouts.push_back(run);
  }
  return dropouts;
}

std::vector<BridgedInterval> FindBridged(const kinematics::Model& model,
                                         const Observations& observations,
                                         const Eigen::MatrixXd& q,
                                         const DataQualityOptions& options) {
  const int n = model.num_dofs();
  const std::vector<std::vector<bool>> observed = DeterminedDofs(model, observations);
  std::vector<std::vector<bool>> determined = observed;
  kinematics::ModelData data(model);
  Eigen::MatrixXd normal(n, n);
  for (int k = 0; k < observations.num_frames(); ++k) {
    if (std::find(observed[k].begin(), observed[k].end(), true) == observed[k].end()) continue;
    const Eigen::VectorXd qk = q.row(k).transpose();
    kinematics::ForwardKinematics(model, qk, &data);
    kinematics::MarkerJacobians(model, qk, &data);
    normal.setZero();
    for (int i = observations.frame_begin[k]; i < observations.frame_begin[k + 1]; ++i) {
      const int j = observations.list[i].marker;
      const std::vector<int>& dofs = model.marker_dofs(j);
      const double w2 = model.markers()[j].weight * model.markers()[j].weight;
      const Eigen::MatrixXd block = w2 * data.J_pWM_q[j].transpose() * data.J_pWM_q[j];
      for (size_t r = 0; r < dofs.size(); ++r) {
        for (size_t c = 0; c < dofs.size(); ++c) normal(dofs[r], dofs[c]) += block(r, c);
      }
    }
    // Columns scaled to unit length, so that angles and lengths compare.
    Eigen::VectorXd scale = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) {
      if (normal(i, i) > 0) scale[i] = 1.0 / std::sqrt(normal(i, i));
    }
    const Eigen::MatrixXd scaled = scale.asDiagonal() * normal * scale.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
    const Eigen::VectorXd lambda = eigen.eigenvalues().cwiseMax(1e-14);
    const Eigen::MatrixXd& v = eigen.eigenvectors();
    for (int i = 0; i < n; ++i) {
      if (!determined[k][i]) continue;
      const double inverse_diagonal = (v.row(i).array().square() / lambda.transpose().array()).sum();
      if (1.0 / inverse_diagonal < options.rank_tolerance) determined[k][i] = false;
    }
  }
  std::vector<BridgedInterval> bridged;
  for (int i = 0; i < n; ++i) {
    std::vector<bool> flags(observations.num_frames());
    for (int k = 0; k < observations.num_frames(); ++k) flags[k] = determined[k][i];
    for (const io::MarkerSpan& run : io::MissingRuns(flags, i, 1)) {
      BridgedInterval interval;
      interval.dof = i;
      interval.start = run.start;
      interval.end = run.end;
      const kinematics::JointLimits* limits = i >= 6 ? &model.joints()[i - 6].limits : nullptr;
      for (int k = run.start; k < run.end; ++k) {
        if (!observed[k][i]) ++interval.unobserved_frames;
        if (limits != nullptr && limits->has_position) {
          const double excess = std::max(q(k, i) - limits->upper, limits->lower - q(k, i));
          interval.worst_limit_violation = std::max(interval.worst_limit_violation, excess);
        }
      }
      bridged.push_back(interval);
    }
  }
  return bridged;
}

}  // namespace wavefit::core::internal
