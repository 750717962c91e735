#pragma once

// Writing a (scaled, calibrated) model back to files that LoadUrdf and LoadMarkerSet read, so a
// performer calibrated on one capture can be reused on others (issue 8).

#include <string>

#include "kinematics/model.h"

namespace wavefit::kinematics {

/// Writes the URDF the model was loaded from (model.source()) with its current body scales baked
/// in: every <joint> origin (movable or fixed) is multiplied by the scale of the body its parent
/// link belongs to, and every <inertial>/<visual>/<collision> origin of a link by the scale of
/// that link's body; everything else (rpy, axes, limits, masses, shapes and meshes) is kept as
/// it is. Loading the result gives the same kinematics with all body scales 1. Written
/// atomically. @returns false with a one-line `error`: no source file, "PATH: ..." (unreadable
/// or not XML, a link of the file missing from the model, output not writable).
bool WriteScaledUrdf(const Model& model, const std::string& path, std::string* error);

/// Writes the markers as a marker-set CSV `marker,link,x,y,z,weight,stiffness` (link = the URDF
/// link carrying each marker's body, x, y, z = p_BM in metres, `%.9g`; stiffness empty when not
/// given), with `comment` (may be empty, may hold several lines) as leading '#' lines. Together
/// with WriteScaledUrdf it reproduces the marker positions of `model`. Written atomically.
bool WriteMarkerSet(const Model& model,
                    const std::string& path,
                    const std::string& comment,
                    std::string* error);

}  // namespace wavefit::kinematics
