#pragma once

// How well a trajectory reproduces the observations, and the data's own noise level.

#include <vector>

#include "core/fit/observations.h"
#include "core/fit/trajectory.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// How well a trajectory reproduces the observations.
struct FitErrors {
  double marker_rms_m = 0;  ///< Over all visible observations.
  double max_error_m = 0;
  std::vector<double> per_frame_rms_m;  ///< Marker RMS of each frame (0 without observations).
  /// The paper's Fig. 6 metric: sqrt of criterion (2) at the frame / visible markers.
  std::vector<double> per_frame_error_m;
  std::vector<double> per_marker_rms_m;  ///< By model marker (NaN when never visible).
  int observations = 0;
};
FitErrors ComputeFitErrors(const kinematics::Model& model,
                           const Observations& observations,
                           const Trajectory& trajectory);
/// The same for one configuration per frame (frames x model.num_dofs()).
FitErrors ComputeFitErrors(const kinematics::Model& model,
                           const Observations& observations,
                           const Eigen::MatrixXd& q);

/// The per-frame marker RMS above which the adaptive loop adds wavelets when
/// RefinementOptions::tolerance_m <= 0, m: derived from EstimateMarkerNoise.
double DefaultToleranceM(const Observations& observations);

/// Marker noise estimate from fourth differences of the measured paths (robust, metres per
/// coordinate), used to derive the default tolerance.
double EstimateMarkerNoise(const Observations& observations);

}  // namespace wavefit::core
