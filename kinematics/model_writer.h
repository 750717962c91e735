#pragma once

// The text of a (scaled, calibrated) model's files, in the formats the URDF loader and the
// marker-set reader read, so a performer calibrated on one capture can be reused on others.
// Reading the source URDF and writing files is core's job (core/fit/model_files.h).

#include <map>
#include <string>

#include "kinematics/model.h"

namespace wavefit::kinematics {

/// The URDF `source_urdf_text` (the text of the file the model was loaded from) with the
/// model's current geometry baked in: every movable joint's origin xyz is the model's (body
/// scales and ScaleJointOffsets factors, re-expressed in the parent link's frame), every fixed
/// joint's origin and every <inertial>/<visual>/<collision> origin is multiplied by the scale of
/// the body its (parent) link belongs to; everything else (rpy, axes, limits, masses, shapes and
/// meshes) is kept as it is, and a leading comment names model.source() and the body scales.
/// Loading the result gives the same kinematics with all body scales 1.
/// @returns false with a one-line `error` "SOURCE: ..." (SOURCE = model.source()): not XML, no
/// <robot> element, a joint whose parent link is not in the model, a malformed origin xyz (the
/// text is not the one the model was loaded from).
bool ScaledUrdfText(const Model& model,
                    const std::string& source_urdf_text,
                    std::string* urdf_text,
                    std::string* error);

/// The markers as marker-set CSV text `marker,link,x,y,z,weight,stiffness` (link = the URDF
/// link carrying each marker's body, x, y, z = p_BM in metres, `%.9g`; stiffness the value
/// `stiffness` gives for the marker's name, empty for a marker it does not name), with `comment`
/// (may be empty, may hold several lines) as leading '#' lines. Together with ScaledUrdfText it
/// reproduces the marker positions of `model`. The stiffness is only carried through: the model
/// does not use it (core/setup/calibration.h does).
std::string MarkerSetCsvText(const Model& model,
                             const std::map<std::string, double>& stiffness,
                             const std::string& comment);

}  // namespace wavefit::kinematics
