#pragma once

// The samples of a clip laid out by frame and model marker, with the fitted marker positions:
// the common ground of the data-quality checks (core/analysis/data_quality.h).

#include <Eigen/Core>
#include <vector>

#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core::internal {

/// The middle element (the upper one of an even count); 0 for none.
double Median(std::vector<double> values);

/// The clip's samples by frame k and model marker j, with the fitted positions.
struct SampleGrid {
  int frames = 0;
  int markers = 0;
  std::vector<int> observation;            // [k * markers + j]: index into observations.list, or -1
  std::vector<Eigen::Vector3d> predicted;  // [k * markers + j]: h_j(q(t_k))

  size_t at(int k, int j) const { return static_cast<size_t>(k) * markers + j; }
  bool visible(int k, int j) const { return observation[at(k, j)] >= 0; }
};

/// The grid of `observations` with the marker positions at poses `q` (frames x DOFs).
SampleGrid MakeGrid(const kinematics::Model& model, const Observations& observations, const Eigen::MatrixXd& q);

}  // namespace wavefit::core::internal
