#include "core/fit/internal/gain_prediction.h"

#include <Eigen/Cholesky>
#include <map>

#include "core/fit/internal/refinement.h"
#include "kinematics/forward_kinematics.h"

namespace wavefit::core::internal {

WaveletGains PredictWaveletGains(const kinematics::Model& model,
                                 const Observations& observations,
                                 const Eigen::MatrixXd& q,
                                 const std::vector<double>& frame_s,
                                 const basis::MultiresolutionBasis& basis,
                                 const std::vector<basis::FunctionId>& candidates) {
  const int n = model.num_dofs();
  WaveletGains result;
  std::vector<CandidateGain>& gains = result.candidates;
  gains.resize(candidates.size());
  basis::MultiresolutionBasis with_candidates = basis;
  for (const basis::FunctionId& id : candidates) with_candidates.AddWavelet(id.level, id.index);
  std::map<FunctionKey, int> slot;
  for (size_t c = 0; c < candidates.size(); ++c) {
    gains[c].id = candidates[c];
    slot[KeyOf(candidates[c])] = static_cast<int>(c);
  }
  std::vector<int> candidate_of(with_candidates.num_active(), -1);
  for (int a = 0; a < with_candidates.num_active(); ++a) {
    const auto it = slot.find(KeyOf(with_candidates.active()[a]));
    if (it != slot.end()) candidate_of[a] = it->second;
  }
  std::vector<Eigen::VectorXd> g(candidates.size(), Eigen::VectorXd::Zero(n));
  std::vector<Eigen::MatrixXd> H(candidates.size(), Eigen::MatrixXd::Zero(n, n));
  kinematics::ModelData data(model);
  Eigen::VectorXd g_k(n);
  Eigen::MatrixXd H_k(n, n);
  std::vector<int> functions;
  std::vector<double> values;
  for (int k = 0; k < observations.num_frames(); ++k) {
    const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
    if (begin == end) continue;
    with_candidates.EvaluateNonzero(frame_s[k], 0, &functions, &values);
    bool spanned = false;
    for (int a : functions) spanned = spanned || candidate_of[a] >= 0;
    const Eigen::VectorXd q_k = q.row(k).transpose();
    kinematics::ForwardKinematics(model, q_k, &data);
    for (int i = begin; i < end; ++i) {
      const double w = model.markers()[observations.list[i].marker].weight;
      result.cost +=
          0.5 * w * w * observations.list[i].weight *
          (data.p_WM[observations.list[i].marker] - observations.list[i].y_W).squaredNorm();
    }
    if (!spanned) continue;
    kinematics::MarkerJacobians(model, q_k, &data);
    g_k.setZero();
    H_k.setZero();
    for (int i = begin; i < end; ++i) {
      const Observation& o = observations.list[i];
      const double w2 =
          model.markers()[o.marker].weight * model.markers()[o.marker].weight * o.weight;
      const Eigen::Vector3d e = data.p_WM[o.marker] - o.y_W;
      const auto& J = data.J_pWM_q[o.marker];
      const std::vector<int>& dofs = model.marker_dofs(o.marker);
      for (size_t a = 0; a < dofs.size(); ++a) {
        g_k[dofs[a]] += w2 * J.col(a).dot(e);
        for (size_t b = 0; b < dofs.size(); ++b)
          H_k(dofs[a], dofs[b]) += w2 * J.col(a).dot(J.col(b));
      }
    }
    for (size_t i = 0; i < functions.size(); ++i) {
      const int c = candidate_of[functions[i]];
      if (c < 0) continue;
      g[c] += values[i] * g_k;
      H[c] += values[i] * values[i] * H_k;
    }
  }
  for (size_t c = 0; c < candidates.size(); ++c) {
    // DOFs no marker of the spanned frames moves have zero rows: a relative ridge keeps the
    // solve defined without changing the gain of the others.
    H[c].diagonal().array() += 1e-9 * std::max(H[c].diagonal().maxCoeff(), 1e-12);
    gains[c].predicted = 0.5 * g[c].dot(H[c].ldlt().solve(g[c]));
  }
  return result;
}

}  // namespace wavefit::core::internal
