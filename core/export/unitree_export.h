#pragma once

// The row layout of Unitree G1/H1 retargeting datasets (e.g. Unitree's LAFAN1 retargeting):
// one row per sample, no header, comma separated:
//   root x, y, z (m, world), root quaternion qx, qy, qz, qw (base orientation in world; qw, qx,
//   qy, qz with QuaternionOrder::kWxyz, as ProtoMotions reads it), then the joint positions (rad) in the model's DOF order (the URDF's, as in trajectory.csv).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "kinematics/model.h"

namespace wavefit::core {

/// Component order of a written quaternion: (x, y, z, w) as Unitree's datasets, or (w, x, y, z).
enum class QuaternionOrder { kXyzw, kWxyz };

/// "xyzw" or "wxyz"; false for another name.
bool ParseQuaternionOrder(const std::string& name, QuaternionOrder* order);

/// The unit quaternion of rotation vector r (R = exp([r]x)), as (x, y, z, w). Continuous in r,
/// so an unwrapped rotation vector gives a sign-continuous quaternion sequence.
Eigen::Vector4d QuaternionXyzwFromRotationVector(const Eigen::Vector3d& r);

/// The rotation vector of a quaternion given as (x, y, z, w) (normalised first), |r| <= pi.
Eigen::Vector3d RotationVectorFromQuaternionXyzw(const Eigen::Vector4d& xyzw);

/// One row per time of `q` (rows = times, columns = model DOFs: base_rx..base_z, joints):
/// 7 + num_joints values, `%.9g`, the quaternion in `order`. Written atomically.
/// @returns false with a one-line error naming `path`.
bool WriteUnitreeCsv(const std::string& path,
                     const kinematics::Model& model,
                     const Eigen::MatrixXd& q,
                     std::string* error,
                     QuaternionOrder order = QuaternionOrder::kXyzw);

/// Reads such a file: one row of values per line. @returns false with "PATH:LINE: ..." on a bad
/// number or a row of a different length.
bool ReadUnitreeCsv(const std::string& path, Eigen::MatrixXd* rows, std::string* error);

}  // namespace wavefit::core
