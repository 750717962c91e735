#include "core/fit/fit_errors.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "kinematics/forward_kinematics.h"

namespace wavefit::core {

double DefaultToleranceM(const Observations& observations) {
  return std::max(0.05e-3, 1.25 * std::sqrt(3.0) * EstimateMarkerNoise(observations));
}

double EstimateMarkerNoise(const Observations& observations) {
  // Fourth differences of each marker's path over five consecutive visible frames: smooth motion
  // contributes d^4y/dt^4 dt^4 (micrometres at mocap rates), white noise of standard deviation
  // sigma per coordinate a variance of 70 sigma^2 (1 + 16 + 36 + 16 + 1); the median keeps fast
  // movements and outliers from dominating.
  std::map<int, std::vector<std::pair<int, Eigen::Vector3d>>> paths;
  for (const Observation& o : observations.list) paths[o.marker].push_back({o.frame, o.y_W});
  std::vector<double> magnitudes;
  for (const auto& [marker, path] : paths) {
    (void)marker;
    for (size_t i = 4; i < path.size(); ++i) {
      if (path[i].first != path[i - 4].first + 4) continue;
      const Eigen::Vector3d d4 = path[i].second - 4 * path[i - 1].second + 6 * path[i - 2].second -
                                 4 * path[i - 3].second + path[i - 4].second;
      for (int c = 0; c < 3; ++c) magnitudes.push_back(std::abs(d4[c]));
    }
  }
  if (magnitudes.empty()) return 0;
  std::nth_element(
      magnitudes.begin(), magnitudes.begin() + magnitudes.size() / 2, magnitudes.end());
  return 1.4826 * magnitudes[magnitudes.size() / 2] / std::sqrt(70.0);
}

FitErrors ComputeFitErrors(const kinematics::Model& model,
                           const Observations& observations,
                           const Trajectory& trajectory) {
  return ComputeFitErrors(model, observations, trajectory.Evaluate(observations.times, 0));
}

FitErrors ComputeFitErrors(const kinematics::Model& model,
                           const Observations& observations,
                           const Eigen::MatrixXd& q) {
  FitErrors errors;
  const int frames = observations.num_frames();
  const int markers = static_cast<int>(model.markers().size());
  kinematics::ModelData data(model);
  errors.per_frame_rms_m.assign(frames, 0.0);
  errors.per_frame_error_m.assign(frames, 0.0);
  std::vector<double> marker_sum(markers, 0.0);
  std::vector<int> marker_count(markers, 0);
  double total = 0;
  for (int k = 0; k < frames; ++k) {
    const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
    if (begin == end) continue;
    kinematics::ForwardKinematics(model, q.row(k).transpose(), &data);
    double frame_sum = 0;
    for (int i = begin; i < end; ++i) {
      const Observation& o = observations.list[i];
      const double e2 = (data.p_WM[o.marker] - o.y_W).squaredNorm();
      frame_sum += e2;
      marker_sum[o.marker] += e2;
      marker_count[o.marker]++;
      errors.max_error_m = std::max(errors.max_error_m, std::sqrt(e2));
    }
    const int n = end - begin;
    total += frame_sum;
    errors.per_frame_rms_m[k] = std::sqrt(frame_sum / n);
    errors.per_frame_error_m[k] = std::sqrt(frame_sum) / n;
  }
  errors.observations = static_cast<int>(observations.list.size());
  errors.marker_rms_m = errors.observations > 0 ? std::sqrt(total / errors.observations) : 0;
  errors.per_marker_rms_m.resize(markers);
  for (int j = 0; j < markers; ++j) {
    errors.per_marker_rms_m[j] =
        marker_count[j] > 0 ? std::sqrt(marker_sum[j] / marker_count[j]) : std::nan("");
  }
  return errors;
}

}  // namespace wavefit::core
