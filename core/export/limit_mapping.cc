#include "core/export/limit_mapping.h"

#include <algorithm>
#include <glog/logging.h>

namespace wavefit::core {

bool ParseLimitMapping(const std::string& name, LimitMapping* mapping) {
  if (name == "none") *mapping = LimitMapping::kNone;
  else if (name == "scale") *mapping = LimitMapping::kScale;
  else return false;
  return true;
}

const char* LimitMappingName(LimitMapping mapping) {
  return mapping == LimitMapping::kScale ? "scale" : "none";
}

std::vector<DofAffineMap> ComputeLimitMapping(const kinematics::Model& model, const Eigen::MatrixXd& q) {
  CHECK_EQ(q.cols(), model.num_dofs()) << "ComputeLimitMapping: one column per DOF";
  std::vector<DofAffineMap> maps(model.num_dofs());
  if (q.rows() == 0) return maps;
  for (int dof = 6; dof < model.num_dofs(); ++dof) {
    const kinematics::JointLimits& limits = model.dof_limits(dof);
    if (!limits.has_position || !(limits.upper > limits.lower)) continue;
    const double lo = q.col(dof).minCoeff(), hi = q.col(dof).maxCoeff();
    if (lo >= limits.lower && hi <= limits.upper) continue;
    DofAffineMap& map = maps[dof];
    if (hi - lo <= limits.upper - limits.lower) {
      map.offset = lo < limits.lower ? limits.lower - lo : limits.upper - hi;
    } else {
      map.scale = (limits.upper - limits.lower) / (hi - lo);
      map.offset = limits.lower - map.scale * lo;
    }
  }
  return maps;
}

void ApplyLimitMapping(const kinematics::Model& model,
                       const std::vector<DofAffineMap>& maps,
                       int derivative,
                       Eigen::MatrixXd* values) {
  CHECK_EQ(static_cast<size_t>(values->cols()), maps.size()) << "ApplyLimitMapping: one map per column";
  for (size_t dof = 0; dof < maps.size(); ++dof) {
    const DofAffineMap& map = maps[dof];
    if (!map.mapped()) continue;
    auto column = values->col(dof);
    if (derivative == 0) {
      const kinematics::JointLimits& limits = model.dof_limits(static_cast<int>(dof));
      for (Eigen::Index k = 0; k < column.size(); ++k) {
        column[k] = std::clamp(map.scale * column[k] + map.offset, limits.lower, limits.upper);
      }
    } else {
      column *= map.scale;
    }
  }
}

}  // namespace wavefit::core
