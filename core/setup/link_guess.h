#pragma once

// Which link each marker of a capture sits on, when even that is not given, in three steps:
//  1. its name, in the Plug-in Gait/CMU family (LKNE, RASI, LFHD: side letter + landmark code)
//     or the OpenSim/Hamner family (R.Knee, L.Thigh.Upper, V.Sacral: side, '.', words), a
//     subject prefix ("Subject:") and '.'/'_'/'-'/' ' separators ignored, names an anatomical
//     segment (pelvis, thigh, shank, foot, thorax, head, upper arm, forearm, hand);
//  2. a marker no name explains joins the named marker whose distance to it varies least over
//     the trial (a rigid cluster), when that distance varies by under rigid_tolerance_m;
//  3. the rest go to the nearest body after a coarse pose: the model at q = 0 rigidly fitted
//     to the named markers (at their segments' centres) in the frame where most are visible.
// The segments are found on the model by its shape, not its link names: the root is the pelvis,
// the limbs are the side-named subtrees (kinematics/limbs.h), the two lowest reach the feet;
// along a limb, the parent bodies of its two longest joint offsets are thigh and shank (upper
// arm and forearm), its deepest body the foot (hand); the body the arms hang from is the thorax
// and the deepest body off the thorax outside the limbs the head.

#include <map>
#include <string>
#include <vector>

#include "core/io/marker_data.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// "pelvis", "thorax", "head", or "l_"/"r_" + "thigh", "shank", "foot", "upper_arm",
/// "forearm", "hand".
/// @returns false when the name matches neither convention.
bool SegmentFromMarkerName(const std::string& label, std::string* segment);

/// The model body of each anatomical segment the model has (see the file comment).
std::map<std::string, int> SegmentBodies(const kinematics::Model& model);

struct LinkGuess {
  std::string marker;  ///< Label as in the capture.
  std::string link;    ///< URDF link of the body; empty when none could be guessed.
  std::string segment; ///< Anatomical segment (by name), or "" for steps 2 and 3.
  std::string rule;    ///< "name", "cluster with MARKER" or "nearest body".
};

struct LinkGuessOptions {
  double rigid_tolerance_m = 0.005;  ///< Largest standard deviation of a rigid distance, m.
};

/// Guesses the link of every marker of `data` on `model` (see the file comment), in data order.
std::vector<LinkGuess> GuessLinks(const kinematics::Model& model,
                                  const io::MarkerData& data,
                                  const LinkGuessOptions& options = LinkGuessOptions());

}  // namespace wavefit::core
