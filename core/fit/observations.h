#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"
#include "kinematics/model.h"
#include "residuals/observations.h"

namespace wavefit::core {

using residuals::Observation;
using residuals::Observations;

/// Collects the visible observations of the matched markers. @returns false with a one-line
/// error naming the source when the clip has fewer than 2 frames or no visible observation.
bool MakeObservations(const kinematics::Model& model,
                      const io::MarkerData& data,
                      const io::MarkerMatch& match,
                      Observations* observations,
                      std::string* error);

}  // namespace wavefit::core
