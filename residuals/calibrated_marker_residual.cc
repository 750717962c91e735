#include "residuals/calibrated_marker_residual.h"

#include <Eigen/Geometry>
#include <algorithm>

#include "kinematics/so3.h"

namespace wavefit::residuals {

CalibratedMarkerResidual::CalibratedMarkerResidual(const kinematics::Model* model,
                                                   const std::vector<int>& group_of_joint,
                                                   int num_groups,
                                                   int marker,
                                                   const Eigen::Vector3d& y_W)
    : model_(model), num_groups_(num_groups), marker_(marker), y_W_(y_W) {
  weight_ = model->markers()[marker].weight;
  for (int b = model->markers()[marker].body; b > 0; b = model->body(b).parent) {
    const int joint = model->body(b).joint;
    path_.push_back({joint, group_of_joint[joint]});
  }
  std::reverse(path_.begin(), path_.end());
  set_num_residuals(3);
  mutable_parameter_block_sizes()->push_back(model->num_dofs());
  if (num_groups > 0) mutable_parameter_block_sizes()->push_back(num_groups);
  mutable_parameter_block_sizes()->push_back(3);
}

std::unique_ptr<ceres::CostFunction> CalibratedMarkerResidual::Create(
    const kinematics::Model* model,
    const std::vector<int>& group_of_joint,
    int num_groups,
    int marker,
    const Eigen::Vector3d& y_W) {
  return std::unique_ptr<ceres::CostFunction>(
      new CalibratedMarkerResidual(model, group_of_joint, num_groups, marker, y_W));
}

bool CalibratedMarkerResidual::Evaluate(double const* const* parameters,
                                        double* residuals,
                                        double** jacobians) const {
  const double* q = parameters[0];
  const double* s = num_groups_ > 0 ? parameters[1] : nullptr;
  const Eigen::Map<const Eigen::Vector3d> p_BM(parameters[num_groups_ > 0 ? 2 : 1]);
  const Eigen::Vector3d r(q[0], q[1], q[2]);
  const Eigen::Vector3d d(q[3], q[4], q[5]);
  const Eigen::Matrix3d R_WR = kinematics::ExpSO3(r);

  // One pass down the marker's path, X_WC = X_WP (R_PC, s p_PC) Motion(theta); remember what the
  // Jacobian columns need (joint axes and origins in the world, scale directions).
  const int n = static_cast<int>(path_.size());
  thread_local std::vector<Eigen::Vector3d> axis_W, p_WJ;
  axis_W.resize(n);
  p_WJ.resize(n);
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_s;
  const bool want_s = jacobians != nullptr && s != nullptr && jacobians[1] != nullptr;
  if (want_s) J_s.setZero(3, num_groups_);
  Eigen::Matrix3d R_WB = R_WR;
  Eigen::Vector3d p_WB = d;
  for (int i = 0; i < n; ++i) {
    const kinematics::Joint& joint = model_->joint(path_[i].joint);
    const int g = path_[i].group;
    const double scale = g >= 0 ? s[g] : 1.0;
    const Eigen::Vector3d offset_W = R_WB * joint.X_PC.translation();
    if (want_s && g >= 0) J_s.col(g) += offset_W;
    p_WB += scale * offset_W;
    R_WB = R_WB * joint.X_PC.linear();
    const double theta = q[6 + path_[i].joint];
    if (joint.type == kinematics::JointType::kPrismatic) {
      p_WB += R_WB * (theta * joint.axis);
    } else {
      R_WB = R_WB * Eigen::AngleAxisd(theta, joint.axis).toRotationMatrix();
    }
    axis_W[i] = R_WB * joint.axis;
    p_WJ[i] = p_WB;
  }
  const Eigen::Vector3d p_WM = R_WB * p_BM + p_WB;
  Eigen::Map<Eigen::Vector3d> e(residuals);
  e = weight_ * (p_WM - y_W_);
  if (jacobians == nullptr) return true;

  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>> J(
        jacobians[0], 3, model_->num_dofs());
    J.setZero();
    // p_WM = R p_RM + d: d/dr = -R [p_RM]x J_r = [p_WM - d]x (-R J_r), d/dd = I.
    J.leftCols<3>() = weight_ * kinematics::Hat(p_WM - d) * (-R_WR * kinematics::RightJacobianSO3(r));
    J.middleCols<3>(3) = weight_ * Eigen::Matrix3d::Identity();
    for (int i = 0; i < n; ++i) {
      const int column = 6 + path_[i].joint;
      if (model_->joint(path_[i].joint).type == kinematics::JointType::kPrismatic) {
        J.col(column) = weight_ * axis_W[i];
      } else {
        J.col(column) = weight_ * axis_W[i].cross(p_WM - p_WJ[i]);
      }
    }
  }
  if (want_s) {
    Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[1], 3, num_groups_);
    J = weight_ * J_s;
  }
  double* J_y = jacobians[num_groups_ > 0 ? 2 : 1];
  if (J_y != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(J_y);
    J = weight_ * R_WB;
  }
  return true;
}

}  // namespace wavefit::residuals
