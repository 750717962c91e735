#pragma once

// Shared by `wavefit calibrate` and `wavefit fit --calibrate`: the calibration flags
// (defined in calibrate_command.cc; fit lists them among its shared flags) and the steps both run.

#include <string>
#include <vector>

#include "core/calibration.h"
#include "core/observations.h"
#include "kinematics/model.h"

namespace wavefit::tools {

/// The calibration flags every command that calibrates accepts.
inline const char* const kCalibrationFlags[] = {
    "symmetric_scales", "calibration_frames", "offset_stiffness", "scale_stiffness",
    "calibration_iterations", "calibrate_scales", "calibrate_offsets"};

/// Copies the calibration flags into `options` (ik left as given). @returns false with a
/// one-line error naming the flag.
bool CalibrationOptionsFromFlags(core::CalibrationOptions* options, std::string* error);

/// Calibrates `*model` on `observations` (read from `source`, named in errors), replaces it by
/// the calibrated model, writes DIR/model.urdf, DIR/markerset.csv and DIR/calibration.json and
/// prints a summary (scales on stderr, one line on stdout).
bool CalibrateAndWrite(const std::string& command,
                       const std::string& source,
                       const core::Observations& observations,
                       const core::CalibrationOptions& options,
                       const std::string& directory,
                       kinematics::Model* model,
                       std::string* error);

/// Places the markers of `*model` named in `links_only` (offsets unknown) on `observations`
/// (core::PlaceMarkers, default options with `ik`), with `neutral` as the neutral standing trial
/// when it is not empty, replacing the model by the placed one, and prints a one-line summary on
/// stderr. @returns false with an error naming `source` (or `neutral_source`, for its errors).
bool PlaceLinksOnlyMarkers(const std::string& command,
                           const std::string& source,
                           const core::Observations& observations,
                           const std::string& neutral_source,
                           const core::Observations& neutral,
                           const std::vector<std::string>& links_only,
                           const core::FrameIkOptions& ik,
                           kinematics::Model* model,
                           std::string* error);

}  // namespace wavefit::tools
