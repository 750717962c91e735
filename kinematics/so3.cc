#include "kinematics/so3.h"

#include <algorithm>
#include <cmath>

namespace wavefit::kinematics {
namespace {

// sin(t)/t and (1 - cos t)/t^2, the latter as 2 sin^2(t/2)/t^2 to avoid cancellation.
void RodriguesCoefficients(double theta, double* a, double* b) {
  const double t2 = theta * theta;
  if (theta < 1e-4) {
    *a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0;
    *b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
  } else {
    const double s = std::sin(0.5 * theta) / (0.5 * theta);
    *a = std::sin(theta) / theta;
    *b = 0.5 * s * s;
  }
}

}  // namespace

Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& r) {
  double a, b;
  RodriguesCoefficients(r.norm(), &a, &b);
  const Eigen::Matrix3d K = Hat(r);
  return Eigen::Matrix3d::Identity() + a * K + b * K * K;
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  // cos t from the trace, sin t from the skew part: atan2 is well conditioned for every t.
  const double cos_theta = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin(t) u
  const double sin_theta = 0.5 * w.norm();
  const double theta = std::atan2(sin_theta, cos_theta);
  if (cos_theta > 0.0) {
    const double scale = theta < 1e-8 ? 0.5 * (1.0 + theta * theta / 6.0) : 0.5 * theta / sin_theta;
    return scale * w;
  }
  // t >= pi/2: the skew part vanishes as t -> pi, so take the axis from the symmetric part,
  // u u^T = ((R + R^T)/2 - cos(t) I) / (1 - cos t), best-conditioned column, sign from the skew
  // part.
  const Eigen::Matrix3d S =
      (0.5 * (R + R.transpose()) - cos_theta * Eigen::Matrix3d::Identity()) / (1.0 - cos_theta);
  int k = 0;
  S.diagonal().maxCoeff(&k);
  Eigen::Vector3d u = S.col(k).normalized();
  if (u.dot(w) < 0.0) u = -u;
  return theta * u;
}

Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  const double t2 = theta * theta;
  double a, b;
  RodriguesCoefficients(theta, &a, &b);
  // c = (t - sin t)/t^3 = (1 - a)/t^2, by series where that cancels.
  const double c = theta < 0.05
                       ? 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0 - t2 * t2 * t2 / 362880.0
                       : (theta - std::sin(theta)) / (t2 * theta);
  const Eigen::Matrix3d K = Hat(r);
  return Eigen::Matrix3d::Identity() - b * K + c * K * K;
}

}  // namespace wavefit::kinematics
