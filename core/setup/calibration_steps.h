#pragma once

// The calibration steps a fit request and `wavefit calibrate` both run: place the markers whose
// offsets the marker set leaves empty, then calibrate and write the calibrated model. Each step
// reports what it did as lines through `note` (the command line prints them).

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/fit/observations.h"
#include "core/setup/calibration.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// Where a step's lines go: `to_stdout` for its one-line summary, else progress and warnings.
using CalibrationNote = std::function<void(const std::string& line, bool to_stdout)>;

/// Calibrates `*model` on `observations` (read from `source`, named in errors), replaces it by
/// the calibrated model and writes DIR/model.urdf, DIR/markerset.csv and DIR/calibration.json.
/// Notes the scales and a summary line.
bool CalibrateAndWrite(const std::string& source,
                       const Observations& observations,
                       const CalibrationOptions& options,
                       const std::string& directory,
                       const CalibrationNote& note,
                       kinematics::Model* model,
                       std::string* error);

/// Places the markers of `*model` named in `links_only` (offsets unknown) on `observations`
/// (PlaceMarkers, default options with `ik` and the known markers' `marker_stiffness`, as
/// CalibrationOptions::marker_stiffness), with `neutral` as the neutral standing trial when
/// it is not empty, replacing the model by the placed one. @returns false with an error naming
/// `source` (or `neutral_source`, for its errors).
bool PlaceLinksOnlyMarkers(const std::string& source,
                           const Observations& observations,
                           const std::string& neutral_source,
                           const Observations& neutral,
                           const std::vector<std::string>& links_only,
                           const FrameIkOptions& ik,
                           const std::map<std::string, double>& marker_stiffness,
                           const CalibrationNote& note,
                           kinematics::Model* model,
                           std::string* error);

}  // namespace wavefit::core
