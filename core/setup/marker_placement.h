#pragma once

// Marker offsets from data when only each marker's link is known (a "links-only" marker set):
// the markers start at their segment's centre (kinematics::SegmentCentres), then
//  1. a few alternations of the per-frame IK (core/fit/frame_ik.h, with its random restarts) on a
//     thinned set of frames and a re-estimate of each unknown offset as the mean of its
//     observations expressed in its body's frame (the least-squares offset for those poses);
//  2. rounds of the calibration solve (core/setup/calibration.h) of poses and offsets together, each
//     from a fresh per-frame IK, the unknown offsets held only by a weak prior
//     (estimated_stiffness) towards where the previous step left them, the known ones by their
//     own stiffness, and the joint angles by a weak prior towards a standing pose: it decides
//     what the motion cannot (a head's markers turned about the neck with the neck turned back).
// The data must move: a marker is placed by the motion of its body relative to the others (a
// static trial leaves the offsets and the poses unidentified). A standing trial in the neutral
// pose may come with it: the markers then start where it puts them, and it is solved with every
// joint solve, deciding what the motion cannot instead of the pose prior.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "core/fit/observations.h"
#include "core/setup/calibration.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct MarkerPlacementOptions {
  int max_frames = 150;  ///< Frames used (evenly spread over those with >= 3 markers), >= 2.
  int alternations = 1;  ///< IK / offset re-estimate passes before the joint solve, >= 1.
  /// Joint solves, each from a fresh per-frame IK on the offsets so far, >= 1; stops early when
  /// one lowers the marker RMS by less than 1 %.
  int rounds = 6;
  /// Calibration stiffness of the unknown offsets in the joint solve, >= 0 (see
  /// CalibrationOptions::offset_stiffness): weak, so the data place them. It replaces their
  /// entries in calibration.marker_stiffness for that solve.
  double estimated_stiffness = 0.01;
  /// The joint solve (its max_frames is replaced by the frames above). Scales are off by
  /// default: the offsets are placed on the model as given. Its marker_stiffness holds the
  /// known markers' stiffness (the marker set's).
  CalibrationOptions calibration;

  MarkerPlacementOptions() {
    calibration.estimate_scales = false;
    calibration.pose_stiffness = 3e-3;
  }
  bool IsValid(std::string* error) const;
};

struct PlacedMarker {
  std::string name;
  std::string link;          ///< URDF link of its body.
  bool estimated = false;    ///< Its offset was unknown (links-only row).
  Eigen::Vector3d p_BM_start = Eigen::Vector3d::Zero();  ///< Body frame, m.
  Eigen::Vector3d p_BM = Eigen::Vector3d::Zero();        ///< Body frame, m, as placed.
  double distance_from_bone_m = 0;  ///< kinematics::DistanceFromBone of p_BM.
  double rms_m = 0;                 ///< Marker RMS in the joint solve; NaN when not observed.
  int observations = 0;
};

struct MarkerPlacementResult {
  std::vector<PlacedMarker> markers;  ///< Model marker order.
  CalibrationResult calibration;      ///< Of the last joint solve.
  int rounds = 0;                     ///< Joint solves run.
  int frames = 0;
  double rms_start_m = 0;  ///< Marker RMS of the first IK pass (offsets at the segment centres).
  double rms_m = 0;        ///< After the joint solve.
};

/// Places the markers named in `estimated` (offsets unknown, e.g. from core::LoadMarkerSet's
/// links_only) of `model` on `observations` of it and writes the model with the placed offsets
/// (and the calibration's scales, if estimated) to `*placed` (may be `&model`'s copy).
/// options.calibration.marker_stiffness is left as given (estimated_stiffness applies to a copy
/// of it). A marker never observed keeps its start (observations
/// 0 in its PlacedMarker). @returns false with a one-line error: invalid options, an unknown
/// marker name, observations not of this model, or no frame with 3 markers.
bool PlaceMarkers(const kinematics::Model& model,
                  const std::vector<std::string>& estimated,
                  const Observations& observations,
                  const MarkerPlacementOptions& options,
                  kinematics::Model* placed,
                  MarkerPlacementResult* result,
                  std::string* error);

/// The same with `neutral`, a standing static trial of the subject in the neutral pose (empty:
/// none), solved with each joint solve (core::Calibrate with a neutral trial): the motion places
/// each marker up to a turn about a joint axis taken back by the joint angle in every frame (head
/// band and neck, wrist bar and pronation, one hand marker and the wrist, nearly so a foot and its
/// ankle); the neutral pose decides that turn, as OpenSim's Scale tool places markers in it, and
/// calibration.pose_stiffness is not used. The joint angles found on other trials are then
/// relative to the subject's standing pose: a joint the subject holds 2 degrees off neutral there
/// is 2 degrees off in every fit, where the motion cannot tell.
/// @returns false as above, or naming a neutral trial that does not belong to the model.
bool PlaceMarkers(const kinematics::Model& model,
                  const std::vector<std::string>& estimated,
                  const Observations& observations,
                  const Observations& neutral,
                  const MarkerPlacementOptions& options,
                  kinematics::Model* placed,
                  MarkerPlacementResult* result,
                  std::string* error);

/// The marker-set CSV text (`marker,link,x,y,z,weight,stiffness`, offsets in the body frame of
/// the link named, at the file geometry: divided by the body scales, so the same --scale and
/// --link_scales give the same markers back; stiffness by marker name from `stiffness`, empty for a
/// marker it does not name), `comment` as leading '#' lines.
std::string PlacedMarkerSetText(const kinematics::Model& placed,
                                const std::map<std::string, double>& stiffness,
                                const std::string& comment);

/// Writes the placed set (PlacedMarkerSetText) to `csv_path` and the report (per marker: offset, start, distance
/// from the bone axis, RMS, observations; overall RMS) as JSON to `report_path`, each
/// atomically. @returns false naming the file that could not be written.
bool WriteMarkerPlacement(const kinematics::Model& placed,
                          const std::map<std::string, double>& stiffness,
                          const MarkerPlacementResult& result,
                          const std::string& csv_path,
                          const std::string& report_path,
                          const std::string& comment,
                          std::string* error);

}  // namespace wavefit::core
