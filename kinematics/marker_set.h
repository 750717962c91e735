#pragma once

// Marker sets: which marker sits where on the model, given as data. Reading a marker-set CSV is
// core's job (core/fit/model_files.h); this unit only checks the markers against the model.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kinematics/model.h"

namespace wavefit::kinematics {

/// One marker of a marker set: marker `name` on URDF link `link` (a link merged by a fixed joint
/// is fine) at p_LM, metres, in that link's frame at the file geometry (the body scales apply).
struct MarkerSpec {
  std::string name;
  std::string link;
  Eigen::Vector3d p_LM = Eigen::Vector3d::Zero();
  /// Weight of its residuals, >= 0.
  double weight = 1.0;
};

/// Adds `markers` to `*model` in order, after any already there. All or nothing: on error
/// `*model` is unchanged and `failed_index` (may be null) receives the index of the offending
/// entry.
/// @returns false with a one-line `error` naming the marker: empty or duplicate name (also
/// against markers already in the model), unknown link, non-finite offset, negative or
/// non-finite weight.
bool AddMarkers(const std::vector<MarkerSpec>& markers,
                Model* model,
                std::string* error,
                int* failed_index = nullptr);

/// The bone of body `body` in its own frame (metres, current geometry): from the body origin (its
/// joint centre) to `end`, the mean origin of the nearest descendant bodies whose origin is not
/// at this one (a knee for the thigh, hips and lumbar for the pelvis). A leaf body has no such
/// end: its bone then points from the nearest ancestor origin elsewhere through its own origin,
/// a quarter of that ancestor distance long (a foot below the ankle, a head above the neck).
/// `leaf` says which. The root body without descendants has a zero-length bone.
struct Bone {
  Eigen::Vector3d end = Eigen::Vector3d::Zero();
  bool leaf = false;
};
Bone BodyBone(const Model& model, int body);

/// Distance (metres) of p_BM from the segment of `body`'s bone (BodyBone), body frame.
double DistanceFromBone(const Model& model, int body, const Eigen::Vector3d& p_BM);

/// Per body, where a marker whose offset is unknown starts (body frame, metres, current scales):
/// the centre of mass of the body's links from the <inertial> origins of `urdf_text` (the URDF the
/// model was loaded from; may be empty) when it has any, else the midpoint of BodyBone. A centre
/// of mass is better for a leaf (a foot's lies forward of the ankle), where the bone only guesses.
std::vector<Eigen::Vector3d> SegmentCentres(const Model& model, const std::string& urdf_text);

}  // namespace wavefit::kinematics
