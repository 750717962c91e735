#include "core/analysis/limits_report.h"

#include <algorithm>
#include <cmath>
#include <glog/logging.h>

namespace wavefit::core {

LimitsReport ComputeLimitsReport(const kinematics::Model& model,
                                 const Eigen::MatrixXd& q,
                                 const Eigen::MatrixXd& qd,
                                 const Eigen::MatrixXd& qdd) {
  CHECK(q.cols() == model.num_dofs() && qd.cols() == q.cols() && qdd.cols() == q.cols())
      << "ComputeLimitsReport: one column per DOF";
  CHECK(qd.rows() == q.rows() && qdd.rows() == q.rows()) << "ComputeLimitsReport: same times";
  LimitsReport report;
  for (int dof = 6; dof < model.num_dofs(); ++dof) {
    JointLimitStats stats;
    stats.name = model.dof_names()[dof];
    const kinematics::JointLimits& limits = model.dof_limits(dof);
    stats.has_position_limits = limits.has_position;
    stats.lower = limits.lower;
    stats.upper = limits.upper;
    stats.has_velocity_limit = limits.has_velocity;
    stats.velocity_limit = limits.velocity;
    if (q.rows() > 0) {
      stats.min_position = q.col(dof).minCoeff();
      stats.max_position = q.col(dof).maxCoeff();
      stats.max_abs_velocity = qd.col(dof).cwiseAbs().maxCoeff();
      stats.max_abs_acceleration = qdd.col(dof).cwiseAbs().maxCoeff();
    }
    for (Eigen::Index k = 0; k < q.rows(); ++k) {
      if (limits.has_position) {
        const double excess = std::max(limits.lower - q(k, dof), q(k, dof) - limits.upper);
        if (excess > 0) {
          ++stats.position_violations;
          stats.worst_position_violation = std::max(stats.worst_position_violation, excess);
        }
      }
      if (limits.has_velocity && limits.velocity > 0) {
        const double excess = std::abs(qd(k, dof)) - limits.velocity;
        if (excess > 0) {
          ++stats.velocity_violations;
          stats.worst_velocity_violation = std::max(stats.worst_velocity_violation, excess);
        }
      }
    }
    report.position_violations += stats.position_violations;
    report.velocity_violations += stats.velocity_violations;
    if (stats.worst_position_violation > report.worst_position_violation) {
      report.worst_position_violation = stats.worst_position_violation;
      report.worst_joint = stats.name;
    }
    report.joints.push_back(std::move(stats));
  }
  return report;
}

}  // namespace wavefit::core
