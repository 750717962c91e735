#pragma once

// The limbs of a model: the subtrees rooted at the top-most bodies whose link name has a side
// token ("l", "r", "left", "right" between underscores, e.g. l_hip_1, left_knee_link,
// leg_left_1); if there are none, the subtrees of the root's child joints. Synthetic dropouts,
// the self-check's hidden limb spans and the link guess all pick among these.

#include <string>
#include <vector>

#include "kinematics/model.h"

namespace wavefit::kinematics {

/// One limb: its top body's link name, the markers on its bodies (may be empty) and the DOFs of
/// the joints in its subtree.
struct Limb {
  std::string name;
  std::vector<int> markers;
  std::vector<int> dofs;
};

/// The limbs of `model` in body order.
std::vector<Limb> FindLimbs(const Model& model);

}  // namespace wavefit::kinematics
