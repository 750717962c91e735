#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// One visible marker measurement y*_j(t_k) (paper eq. 2): model marker j at frame k, metres.
struct Observation {
  int frame;
  int marker;  ///< Index into kinematics::Model::markers().
  Eigen::Vector3d y_W;
};

/// The measurements of a clip, in the solver's terms: frame times, and the visible observations
/// of the model's markers grouped by frame (occluded markers have no entry).
struct Observations {
  std::vector<double> times;  ///< s, one per frame
  double rate = 0;            ///< Hz
  std::vector<Observation> list;        ///< sorted by frame, then marker
  std::vector<int> frame_begin;         ///< list index of each frame's first observation; size frames + 1
  int num_model_markers = 0;
  int num_frames() const { return static_cast<int>(times.size()); }
  double start_time() const { return times.front(); }
  double duration() const { return times.back() - times.front(); }
  /// Normalised time s in [0, 1] of every frame.
  std::vector<double> NormalisedTimes() const;
};

/// Collects the visible observations of the matched markers. @returns false with a one-line
/// error naming the source when the clip has fewer than 2 frames or no visible observation.
bool MakeObservations(const kinematics::Model& model,
                      const io::MarkerData& data,
                      const io::MarkerMatch& match,
                      Observations* observations,
                      std::string* error);

}  // namespace wavefit::core
