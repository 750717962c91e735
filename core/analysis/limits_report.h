#pragma once

// Per-joint limit statistics of a sampled trajectory (report.json's "limits" section).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kinematics/model.h"

namespace wavefit::core {

/// Statistics of one joint DOF over the samples (rad, rad/s, rad/s^2; m for prismatic joints).
struct JointLimitStats {
  std::string name;
  double min_position = 0, max_position = 0;
  double max_abs_velocity = 0, max_abs_acceleration = 0;
  bool has_position_limits = false;
  double lower = 0, upper = 0;  ///< URDF position limits (when has_position_limits).
  bool has_velocity_limit = false;
  double velocity_limit = 0;  ///< URDF velocity limit (when has_velocity_limit).
  /// Samples with q < lower or q > upper, and the largest excess (0 when none).
  int position_violations = 0;
  double worst_position_violation = 0;
  /// Samples with |q'| > velocity_limit, and the largest excess.
  int velocity_violations = 0;
  double worst_velocity_violation = 0;
};

struct LimitsReport {
  std::vector<JointLimitStats> joints;  ///< The model's joint DOFs (6...), in DOF order.
  int position_violations = 0;          ///< Sum over joints.
  double worst_position_violation = 0;  ///< Largest over joints (rad or m).
  std::string worst_joint;              ///< Joint of the largest violation, "" when none.
  int velocity_violations = 0;
};

/// Statistics from samples at the same times of q, q' and q'' (rows = times, columns = the
/// model's DOFs; e.g. Trajectory::Evaluate at the output rate).
/// @pre the three matrices have model.num_dofs() columns and equal row counts.
LimitsReport ComputeLimitsReport(const kinematics::Model& model,
                                 const Eigen::MatrixXd& q,
                                 const Eigen::MatrixXd& qd,
                                 const Eigen::MatrixXd& qdd);

}  // namespace wavefit::core
