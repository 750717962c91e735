#pragma once

// Rotations as rotation vectors (exponential coordinates of SO(3)): the floating base orientation
// r of the paper's g(r, d) (eq. 1) is splined like every other coordinate, so its exponential map
// and the derivative of that map are needed in closed form. Conventions as in Sola et al., "A
// micro Lie theory for state estimation in robotics" (2018): R(r + dr) ~= R(r) Exp(J_r(r) dr).

#include <Eigen/Core>

namespace wavefit::kinematics {

/// The skew-symmetric matrix [v]x with [v]x u = v x u.
Eigen::Matrix3d Hat(const Eigen::Vector3d& v);

/// R = Exp(r): rotation by |r| radians about r / |r| (Rodrigues). Exact to rounding for every r,
/// including |r| -> 0 (series) and |r| >= pi.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& r);

/// r = Log(R) with |r| in [0, pi], the inverse of ExpSO3 on that ball. `R` must be a rotation
/// matrix (orthonormal, det +1) to rounding. Near |r| = pi the axis is recovered from the
/// symmetric part of R, so the result is accurate there too (the sign of r at exactly pi is
/// arbitrary).
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

/// Right Jacobian J_r(r) of the exponential map: Exp(r + dr) ~= Exp(r) Exp(J_r(r) dr), so
/// d(Exp(r) p)/dr = -Exp(r) [p]x J_r(r). Uses series for small |r|; regular for |r| < 2 pi.
Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& r);

}  // namespace wavefit::kinematics
