#pragma once

// The data side of calibration and marker placement (core/setup/calibration.cc,
// core/setup/marker_placement.cc): which frames they solve on, the scale groups, the averaged
// frame of a standing trial, and the marker errors they report.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/fit/observations.h"
#include "core/setup/calibration.h"
#include "kinematics/model.h"

namespace wavefit::core::internal {

/// Scale groups: joints with an offset from their parent body's origin; with `symmetric`, a left
/// and a right joint whose names differ only in a side token (l, r, left, right between
/// underscores, any case) share one group.
std::vector<ScaleGroup> MakeGroups(const kinematics::Model& model, bool symmetric);

/// Marker RMS of the given poses (one per frame of `obs`) and geometry over `obs`: over all
/// observations, per-frame RMS averaged over the frames with observations, and per marker (NaN
/// when not observed).
void MarkerErrors(const kinematics::Model& model,
                  const Observations& obs,
                  const std::vector<Eigen::VectorXd>& poses,
                  double* rms,
                  double* mean_frame_rms,
                  std::vector<double>* marker_rms);

/// Frames of `observations` with at least 3 markers, evenly thinned to max_frames (indices).
std::vector<int> CalibrationFrames(const Observations& observations, int max_frames);

/// The given frames of `observations` as their own observations, frame numbers from 0.
Observations SubsetOfFrames(const Observations& observations, const std::vector<int>& frames);

/// One frame of a standing trial: each marker at its mean over `sub` in the frame of the base at
/// `poses` (a standing subject may still sway or step), placed with the base pose of the middle
/// frame, and that frame's pose.
void AverageStandingFrame(const kinematics::Model& model,
                          const Observations& sub,
                          const std::vector<Eigen::VectorXd>& poses,
                          Observations* one,
                          Eigen::VectorXd* pose);

/// Per joint, the range of its middle 90 % of `poses`; of those, the 90th percentile (rad).
double JointRange(const kinematics::Model& model, const std::vector<Eigen::VectorXd>& poses);

/// False with "WHAT observations ..." when `observations` do not belong to `model`'s markers or
/// hold a bad marker index or a non-finite position.
bool CheckObservations(const kinematics::Model& model,
                       const Observations& observations,
                       const std::string& what,
                       std::string* error);

}  // namespace wavefit::core::internal
