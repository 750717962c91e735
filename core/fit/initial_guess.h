#pragma once

#include <Eigen/Core>
#include <vector>

#include "basis/multiresolution_basis.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// Per-frame floating-base poses from a rigid fit (Kabsch) of the markers of one body: the root
/// body, or else the body nearest the root with at least 3 visible markers in that frame, with
/// the joints at zero. Frames where no body qualifies take the pose of the nearest frame that
/// has one. Rotation vectors are unwrapped to be continuous in time (|r| may exceed pi), so a
/// spline through them does not jump where the log map would.
/// The first frame's rotation vector is the equivalent nearest `reference`.
/// @returns frames x 6 (r, d), or an empty matrix when no frame has a body with 3 markers.
Eigen::MatrixXd InitialBasePoses(const kinematics::Model& model,
                                 const Observations& observations,
                                 const Eigen::Vector3d& reference = Eigen::Vector3d::Zero());

/// Rigid transform (R, d) minimising sum |R a_i + d - b_i|^2 (Kabsch / Umeyama without scale).
void RigidFit(const std::vector<Eigen::Vector3d>& a,
              const std::vector<Eigen::Vector3d>& b,
              Eigen::Matrix3d* R,
              Eigen::Vector3d* d);

/// The rotation vector of R closest to `reference` among its equivalents r + 2 pi n r/|r|.
Eigen::Vector3d UnwrappedRotationVector(const Eigen::Matrix3d& R, const Eigen::Vector3d& reference);

/// Coefficients (basis.num_active() x model.num_dofs()) of the initial trajectory: `poses`
/// (frames x 6 base poses, or frames x num_dofs full configurations) projected onto the basis by
/// least squares; with base poses only, every joint is constant at 0 clamped into its limits.
Eigen::MatrixXd InitialCoefficients(const kinematics::Model& model,
                                    const basis::MultiresolutionBasis& basis,
                                    const std::vector<double>& frame_s,
                                    const Eigen::MatrixXd& poses);

}  // namespace wavefit::core
