#include "core/fit/internal/robust_weights.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>

#include "kinematics/forward_kinematics.h"

namespace wavefit::core::internal {

bool AppliesLossByReweighting(const FitOptions& options) {
  return options.marker_loss.type != LossType::kNone && options.marker_loss.reweight &&
         options.solver.compress_frames && options.solver.block_layout == BlockLayout::kChain;
}

std::vector<double> ResidualNorms(const kinematics::Model& model,
                                  const Observations& observations,
                                  const Eigen::MatrixXd& q) {
  std::vector<double> norms(observations.list.size());
  kinematics::ModelData data(model);
  for (int k = 0; k < observations.num_frames(); ++k) {
    const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
    if (begin == end) continue;
    kinematics::ForwardKinematics(model, q.row(k).transpose(), &data);
    for (int i = begin; i < end; ++i) {
      const Observation& o = observations.list[i];
      norms[i] = (data.p_WM[o.marker] - o.y_W).norm();
    }
  }
  return norms;
}

std::vector<double> RobustWeights(const kinematics::Model& model,
                                  const Observations& observations,
                                  const std::vector<double>& norms,
                                  const RobustLossOptions& loss,
                                  double noise_m,
                                  const RobustScale& scale) {
  const int n = static_cast<int>(observations.list.size());
  CHECK_EQ(norms.size(), observations.list.size());
  std::vector<double> weights(n, 1.0);
  if (loss.type == LossType::kNone || n == 0) return weights;
  std::vector<std::vector<double>> per_marker(model.markers().size());
  for (int i = 0; i < n; ++i) per_marker[observations.list[i].marker].push_back(norms[i]);
  const double noise_scale = scale.noise_factor * std::sqrt(3.0) * noise_m;
  std::vector<double> marker_scale(per_marker.size(), noise_scale);
  for (size_t j = 0; j < per_marker.size(); ++j) {
    std::vector<double>& r = per_marker[j];
    if (r.empty()) continue;
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    marker_scale[j] = std::max(noise_scale, scale.median_factor * r[r.size() / 2]);
  }
  for (int i = 0; i < n; ++i) {
    const double c = marker_scale[observations.list[i].marker];
    if (!(c > 0)) continue;  // a noiseless capture fitted exactly: nothing to down-weight
    const double r = norms[i];
    weights[i] = loss.type == LossType::kCauchy ? 1.0 / (1.0 + (r * r) / (c * c)) : std::min(1.0, c / r);
  }
  return weights;
}

void ApplyWeights(const Observations& observations,
                  const std::vector<double>& weights,
                  double inlier_weight,
                  Observations* weighted,
                  Observations* inliers) {
  CHECK_EQ(weights.size(), observations.list.size());
  *weighted = observations;
  for (size_t i = 0; i < weights.size(); ++i) weighted->list[i].weight = weights[i];
  *inliers = observations;
  inliers->list.clear();
  inliers->frame_begin.assign(1, 0);
  for (int k = 0; k < observations.num_frames(); ++k) {
    for (int i = observations.frame_begin[k]; i < observations.frame_begin[k + 1]; ++i) {
      if (weights[i] >= inlier_weight) inliers->list.push_back(observations.list[i]);
    }
    inliers->frame_begin.push_back(static_cast<int>(inliers->list.size()));
  }
}

}  // namespace wavefit::core::internal
