#pragma once

// Marker sets: which marker sits where on the model. CSV, header `marker,link,x,y,z[,weight]`
// (any column order; other columns are ignored), one marker a row: p_LM = (x, y, z) in metres in
// the frame of URDF link `link` (a link merged by a fixed joint is fine), weight >= 0, default 1.
// '#' starts a comment line; blank lines are skipped.

#include <string>

#include "kinematics/model.h"

namespace wavefit::kinematics {

/// Adds the markers of `path` to `*model` (after any already there). All or nothing: on error
/// `*model` is unchanged.
/// @returns false with a one-line `error`: "PATH: ..." (unreadable, missing header column) or
/// "PATH:LINE: ..." (unknown link, duplicate marker, bad number, missing value, negative weight or stiffness).
bool LoadMarkerSet(const std::string& path, Model* model, std::string* error);

}  // namespace wavefit::kinematics
