#pragma once

// coefficients.json: enough to evaluate a trajectory again (degree, levels, active set,
// coefficients, DOF names, time span; or the samples; or the windows, each as one of those, and
// the blend spans), format "wavefit-trajectory-1".

#include <memory>
#include <string>

#include "core/fit/trajectory.h"

namespace wavefit::core {

/// Writes atomically. @returns false with a one-line error naming the file.
bool WriteTrajectoryJson(const Trajectory& trajectory, const std::string& path, std::string* error);

/// @returns false with a one-line error naming the file for anything but a valid file.
bool ReadTrajectoryJson(const std::string& path, std::shared_ptr<const Trajectory>* trajectory, std::string* error);

/// As ReadTrajectoryJson, from the file's text in memory; `name` is used in messages.
bool ParseTrajectoryJson(const std::string& text,
                         const std::string& name,
                         std::shared_ptr<const Trajectory>* trajectory,
                         std::string* error);

}  // namespace wavefit::core
