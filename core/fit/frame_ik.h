#pragma once

// Per-frame inverse kinematics, the sequential baseline of paper §2: criterion (2),
//
//   min_q 1/2 sum_j |w_j (h_j(q) - y*_j(t_k))|^2   subject to the joint limits,
//
// solved frame by frame with Ceres, each frame warm-started from the previous one (the first
// from the rigid fit of the base, with random restarts of every limb chain). A frame whose
// error jumps far above the running typical error is solved again with restarts. A DOF that no
// visible marker of a frame depends on is filled by cubic interpolation of its recovered values
// (the paper's "interpolating the recovered joints").

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/fit/fit_errors.h"
#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct FrameIkResult {
  Eigen::MatrixXd poses;  ///< frames x model.num_dofs(), undetermined DOFs filled
  /// Frames where some DOF had no visible marker depending on it (or fewer than 3 markers were
  /// visible), ascending.
  std::vector<int> underdetermined_frames;
  /// How well the poses reproduce the observations (per frame, per marker, overall).
  FitErrors errors;
  int iterations = 0;       ///< Ceres iterations over all frames and restarts.
  double seconds = 0;       ///< Time inside Ceres.
  std::string termination;  ///< Of the last frame's solve.
};

/// Per frame and DOF: does some visible marker depend on it (false throughout frames with fewer
/// than 3 visible markers)?
std::vector<std::vector<bool>> DeterminedDofs(const kinematics::Model& model,
                                              const Observations& observations);

/// The frames where some DOF is not determined (DeterminedDofs), ascending.
std::vector<int> UnderdeterminedFrames(const kinematics::Model& model,
                                       const Observations& observations);

/// Solves every frame of `observations`, the base started from `base_poses` (frames x 6, see
/// InitialBasePoses). @returns false with a one-line error for invalid options or sizes.
bool SolveFrameIk(const kinematics::Model& model,
                  const Observations& observations,
                  const FrameIkOptions& options,
                  const Eigen::MatrixXd& base_poses,
                  FrameIkResult* result,
                  std::string* error);

/// SolveFrameIk with the base started from InitialBasePoses(model, observations, reference).
/// @returns false also when no frame has 3 visible markers on one body.
bool SolveFrameIk(const kinematics::Model& model,
                  const Observations& observations,
                  const FrameIkOptions& options,
                  FrameIkResult* result,
                  std::string* error,
                  const Eigen::Vector3d& base_rotation_reference = Eigen::Vector3d::Zero());

}  // namespace wavefit::core
