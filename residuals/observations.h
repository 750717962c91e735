#pragma once

// The measurements a fit explains, in the solver's terms. They sit with the residuals because
// the marker residuals and the residual terms read them; core builds them from captures
// (core/fit/observations.h).

#include <Eigen/Core>
#include <vector>

namespace wavefit::kinematics {
class Model;
}

namespace wavefit::residuals {

/// One visible marker measurement y*_j(t_k) (paper eq. 2): model marker j at frame k, metres,
/// world frame.
struct Observation {
  int frame;
  int marker;  ///< Index into kinematics::Model::markers().
  Eigen::Vector3d y_W;
  /// Multiplies the observation's squared residual in the compressed frames: 1, or the robust
  /// loss's reweighting (core/fit/internal/robust_weights.h).
  double weight = 1;
};

/// Frame times, and the visible observations of the model's markers grouped by frame (occluded
/// markers have no entry).
struct Observations {
  std::vector<double> times;  ///< s, one per frame, increasing
  double rate = 0;            ///< Hz
  std::vector<Observation> list;  ///< sorted by frame, then marker
  std::vector<int> frame_begin;   ///< list index of each frame's first observation; size frames + 1
  int num_model_markers = 0;
  int num_frames() const { return static_cast<int>(times.size()); }
  double start_time() const { return times.front(); }
  double duration() const { return times.back() - times.front(); }
  /// Normalised time s in [0, 1] of every frame: s = (t - start_time) / duration.
  std::vector<double> NormalisedTimes() const;
};

/// Per frame and DOF: does some visible marker of the frame depend on the DOF?
std::vector<std::vector<bool>> ObservedDofs(const kinematics::Model& model, const Observations& observations);

}  // namespace wavefit::residuals
