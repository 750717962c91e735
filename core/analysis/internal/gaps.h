#pragma once

// What the markers do not show: dropouts (a marker out of view) and the DOFs the prior bridges
// (core/analysis/data_quality.h, BridgedInterval).

#include <Eigen/Core>
#include <vector>

#include "core/analysis/data_quality.h"
#include "core/analysis/internal/sample_grid.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core::internal {

/// Each marker's runs out of view of at least `min_frames` frames, by marker.
std::vector<io::MarkerSpan> FindDropouts(const SampleGrid& grid, int min_frames);

/// The runs of frames where a DOF is not determined by the markers at poses `q`: unobserved, or
/// its scaled normal matrix's inverse diagonal above 1 / rank_tolerance.
std::vector<BridgedInterval> FindBridged(const kinematics::Model& model,
                                         const Observations& observations,
                                         const Eigen::MatrixXd& q,
                                         const DataQualityOptions& options);

}  // namespace wavefit::core::internal
