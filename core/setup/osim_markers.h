#pragma once

// OpenSim marker sets on our model: the <MarkerSet> of an OpenSim model (.osim, 3.x bodies
// with nested joints and `<body>`/`<location>` markers, or 4.x `<BodySet>`/`<JointSet>` with
// offset frames and `<socket_parent_frame>` markers) or a stand-alone MarkerSet.xml, converted
// with a map from OpenSim bodies to our links:
//  - a marker on an OpenSim body mapped to the same link as its parent body is first expressed
//    in that parent (a calcaneus marker in the talus, so both sit on our foot);
//  - OpenSim frames are Y up, X forward, Z right; ours X forward, Y left, Z up:
//    (x, y, z) -> (x, -z, y), through each body's orientation in the ground at the default pose;
//  - an OpenSim body's origin is its joint centre, as ours: an offset carries over; the root
//    (pelvis), whose origin OpenSim and we put elsewhere, is re-expressed relative to the mean of
//    its child joint centres (the hips), mapped to ours.
// Joint translations that are functions of coordinates (a knee's rolling) are taken at their
// fixed location only: a few millimetres, for a calibration to take up.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "kinematics/model.h"

namespace wavefit::core {

struct OsimMarkerRow {
  std::string marker;
  std::string link;   ///< Our link (the URDF link of the body).
  Eigen::Vector3d p_BM = Eigen::Vector3d::Zero();  ///< In that body's frame, metres.
  std::string osim_body;
};

/// Reads `osim_body,link` rows (header required; '#' comments) from `path`.
bool ReadOsimBodyMap(const std::string& path, std::map<std::string, std::string>* body_map, std::string* error);

/// Converts the markers of OpenSim file `path` (see the file comment) onto `model`.
/// `joints_path` (may be empty) is an .osim giving the bodies and joints when `path` is a bare
/// MarkerSet.xml; without any joints only offsets on mapped bodies carry over unchanged (every body
/// taken as its own group, the root without re-expression).
/// @returns false with a one-line error "PATH: ...": unreadable or not XML, no markers, a marker
/// without a body or location, a body missing from the map, a link not in the model.
bool ConvertOsimMarkers(const std::string& path,
                        const std::string& joints_path,
                        const std::map<std::string, std::string>& body_map,
                        const kinematics::Model& model,
                        std::vector<OsimMarkerRow>* rows,
                        std::string* error);

}  // namespace wavefit::core
