#pragma once

// The paper's mapping of a recovered trajectory into the robot's joint ranges (Ude, Atkeson &
// Riley 2000, §4): after the fit, each joint trajectory is scaled and translated so that its
// range [min, max] lies inside the joint's position limits [lower, upper]. A per-DOF affine map
// q' = scale * q + offset, applied to positions, and its scale to velocities and accelerations.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kinematics/model.h"

namespace wavefit::core {

enum class LimitMapping { kNone, kScale };

/// "none" | "scale". @returns false on anything else.
bool ParseLimitMapping(const std::string& name, LimitMapping* mapping);
const char* LimitMappingName(LimitMapping mapping);

/// q' = scale * q + offset (rad or m).
struct DofAffineMap {
  double scale = 1;
  double offset = 0;
  bool mapped() const { return scale != 1 || offset != 0; }
};

/// One map per DOF of `model` from the sampled positions `q` (rows = times, columns = DOFs).
/// The six base DOFs and joints without position limits get the identity. A joint whose
/// [min, max] already lies in [lower, upper] is left alone; one whose range is no wider than
/// the limits is translated by the least amount that brings it inside (scale 1); a wider one is
/// scaled by (upper - lower) / (max - min) and translated so that min -> lower, max -> upper.
/// @pre q.cols() == model.num_dofs().
std::vector<DofAffineMap> ComputeLimitMapping(const kinematics::Model& model, const Eigen::MatrixXd& q);

/// Applies the maps to samples of derivative 0 (positions: scale and offset, then clamped to the
/// limits so rounding cannot leave them outside), 1 or 2 (velocities, accelerations: scale).
/// @pre values->cols() == maps.size().
void ApplyLimitMapping(const kinematics::Model& model,
                       const std::vector<DofAffineMap>& maps,
                       int derivative,
                       Eigen::MatrixXd* values);

}  // namespace wavefit::core
