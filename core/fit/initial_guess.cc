#include "core/fit/initial_guess.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>

#include "kinematics/forward_kinematics.h"

namespace wavefit::core {

void RigidFit(const std::vector<Eigen::Vector3d>& a,
              const std::vector<Eigen::Vector3d>& b,
              Eigen::Matrix3d* R,
              Eigen::Vector3d* d) {
  const int n = static_cast<int>(a.size());
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    ca += a[i];
    cb += b[i];
  }
  ca /= n;
  cb /= n;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) S(2, 2) = -1;
  *R = svd.matrixV() * S * svd.matrixU().transpose();
  *d = cb - *R * ca;
}

Eigen::Vector3d UnwrappedRotationVector(const Eigen::Matrix3d& R, const Eigen::Vector3d& reference) {
  const Eigen::AngleAxisd angle_axis(R);
  const double angle = angle_axis.angle();
  if (angle < 1e-12) {
    // Identity: the candidates are 2 pi n u for any u; the nearest to the reference is along it.
    const double norm = reference.norm();
    if (norm < M_PI) return Eigen::Vector3d::Zero();
    const double n = std::round(norm / (2 * M_PI));
    return reference / norm * (2 * M_PI * n);
  }
  const Eigen::Vector3d axis = angle_axis.axis();
  Eigen::Vector3d best = angle * axis;
  double best_distance = (best - reference).norm();
  // r = (angle + 2 pi n) axis are all the same rotation; search the n nearest the reference.
  const double along = reference.dot(axis);
  const double center = std::round((along - angle) / (2 * M_PI));
  for (double n = center - 1; n <= center + 1; n += 1) {
    const Eigen::Vector3d candidate = (angle + 2 * M_PI * n) * axis;
    const double distance = (candidate - reference).norm();
    if (distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

Eigen::MatrixXd InitialBasePoses(const kinematics::Model& model,
                                 const Observations& observations,
                                 const Eigen::Vector3d& first_reference) {
  const int num_markers = static_cast<int>(model.markers().size());
  kinematics::ModelData home(model);
  kinematics::ForwardKinematics(model, Eigen::VectorXd::Zero(model.num_dofs()), &home);
  // Bodies carrying markers, nearest the root first (fewest joints on the path), then by count.
  std::map<int, std::vector<int>> body_markers;
  for (int j = 0; j < num_markers; ++j) body_markers[model.markers()[j].body].push_back(j);
  std::vector<std::pair<int, int>> order;  // (depth, body)
  for (const auto& [body, markers] : body_markers) {
    order.push_back({static_cast<int>(model.marker_dofs(markers.front()).size()), body});
  }
  std::sort(order.begin(), order.end());

  const int frames = observations.num_frames();
  Eigen::MatrixXd poses(frames, 6);
  std::vector<bool> have(frames, false);
  std::vector<int> body_of_marker(num_markers);
  for (int j = 0; j < num_markers; ++j) body_of_marker[j] = model.markers()[j].body;
  for (int k = 0; k < frames; ++k) {
    std::map<int, std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector3d>>> pairs;
    for (int i = observations.frame_begin[k]; i < observations.frame_begin[k + 1]; ++i) {
      const Observation& o = observations.list[i];
      auto& entry = pairs[body_of_marker[o.marker]];
      entry.first.push_back(home.p_WM[o.marker]);
      entry.second.push_back(o.y_W);
    }
    for (const auto& [depth, body] : order) {
      (void)depth;
      const auto it = pairs.find(body);
      if (it == pairs.end() || it->second.first.size() < 3) continue;
      Eigen::Matrix3d R;
      Eigen::Vector3d d;
      RigidFit(it->second.first, it->second.second, &R, &d);
      poses.block<1, 3>(k, 0) = Eigen::AngleAxisd(R).angle() * Eigen::AngleAxisd(R).axis().transpose();
      poses.block<1, 3>(k, 3) = d.transpose();
      have[k] = true;
      break;
    }
  }
  int first = -1;
  for (int k = 0; k < frames; ++k) {
    if (have[k]) {
      first = k;
      break;
    }
  }
  if (first < 0) return Eigen::MatrixXd();
  // Fill frames without a fit from the nearest frame that has one, then unwrap.
  int previous = -1;
  for (int k = 0; k < frames; ++k) {
    if (have[k]) {
      previous = k;
      continue;
    }
    int next = k + 1;
    while (next < frames && !have[next]) ++next;
    const int source = previous < 0 ? next : (next >= frames || k - previous <= next - k ? previous : next);
    poses.row(k) = poses.row(source);
  }
  Eigen::Vector3d reference = first_reference;
  for (int k = 0; k < frames; ++k) {
    const Eigen::Vector3d r = poses.block<1, 3>(k, 0).transpose();
    const double angle = r.norm();
    const Eigen::Matrix3d R =
        angle < 1e-15 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
    const Eigen::Vector3d unwrapped = UnwrappedRotationVector(R, reference);
    poses.block<1, 3>(k, 0) = unwrapped.transpose();
    reference = unwrapped;
  }
  return poses;
}

Eigen::MatrixXd InitialCoefficients(const kinematics::Model& model,
                                    const basis::MultiresolutionBasis& basis,
                                    const std::vector<double>& frame_s,
                                    const Eigen::MatrixXd& poses) {
  const int n = basis.num_active();
  Eigen::MatrixXd coefficients = Eigen::MatrixXd::Zero(n, model.num_dofs());
  // Least squares projection of the base poses; a tiny ridge keeps functions with little data
  // support (wavelets near a gap) well defined.
  const Eigen::SparseMatrix<double> phi = basis.Evaluate(frame_s, 0);
  Eigen::MatrixXd normal = Eigen::MatrixXd(phi.transpose() * phi);
  normal.diagonal().array() += 1e-9 * std::max(1.0, normal.diagonal().maxCoeff());
  const Eigen::MatrixXd projected = normal.ldlt().solve(phi.transpose() * poses);
  if (poses.cols() == model.num_dofs()) return projected;
  coefficients.leftCols(6) = projected.leftCols(6);
  // B-splines sum to one, so equal coefficients give a constant joint value.
  for (int dof = 6; dof < model.num_dofs(); ++dof) {
    const auto& limits = model.dof_limits(dof);
    double value = 0;
    if (limits.has_position) value = std::clamp(0.0, limits.lower, limits.upper);
    for (int a = 0; a < n; ++a) {
      coefficients(a, dof) = basis.active()[a].is_wavelet ? 0.0 : value;
    }
  }
  return coefficients;
}

}  // namespace wavefit::core
