#pragma once

// Writing a (scaled, calibrated) model back to files that LoadUrdf and LoadMarkerSet read, so a
// performer calibrated on one capture can be reused on others (issue 8).

#include <string>

#include "kinematics/model.h"

namespace wavefit::kinematics {

/// Writes the URDF the model was loaded from (model.source()) with its current geometry baked in:
/// every movable joint's origin xyz is the model's (body scales and ScaleJointOffsets factors,
/// re-expressed in the parent link's frame), every fixed joint's origin and every
/// <inertial>/<visual>/<collision> origin is multiplied by the scale of the body its (parent)
/// link belongs to; everything else (rpy, axes, limits, masses, shapes and meshes) is kept as it
/// is. Loading the result gives the same kinematics with all body scales 1. Written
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
