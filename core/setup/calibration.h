#pragma once

// Performer calibration: segment scales and marker offsets estimated from a capture,
// jointly with the poses, in one Ceres problem.
//
// Unknowns:
//  - one pose q_k (model.num_dofs()) per calibration frame: up to max_frames frames with at least
//    3 visible markers, spread evenly over the observations given (a clip, a window of it, or a
//    separate static / range-of-motion trial); started from the sequential per-frame IK with the
//    model as given (core/fit/fit.h, Method::kSequential);
//  - scale factors s_g of scale groups: each joint whose origin is not at its parent body's
//    origin (a bone length along the joint offset: thigh, shank, hip centre, lumbar height, ...)
//    is a group, its offset multiplied by s_g (relative to the model as given; applied with
//    kinematics::ScaleJointOffsets); with symmetric_scales, a left and a right joint whose names
//    differ only in a side token (l, r, left, right between underscores, as kinematics/limbs.h's limbs)
//    share one group;
//  - every marker's offset p_BM (body frame, metres).
// Cost (all 1/2 sum of squares, metres):
//   sum_jk |w_j (h_j(q_k; s, p_BM_j) - y*_jk)|^2               markers (CalibratedMarkerResidual)
// + sum_j  n_j (k_j w_j)^2 |p_BM_j - p_BM_j,0|^2                 offset priors
// + sum_g  N (c L_g)^2 (s_g - 1)^2                              scale priors
// + sum_k  p^2 |theta_k - theta_0|^2                            pose priors (pose_stiffness p)
// with n_j the observations of marker j among the N calibration frames, k_j its stiffness
// (marker_stiffness: the marker set's `stiffness` column; else offset_stiffness) and L_g the root-sum-square length of
// the group's joint offsets. So moving marker j by delta must lower its mean squared error by
// more than (k_j delta)^2, and changing a bone length by Delta costs like one marker c Delta off
// in every frame: the priors keep the physical meaning where the data cannot tell (a marker offset
// and a segment length trade off; a leaf body's markers can turn about its last joint axis).
// Scales are bounded to [min_scale, max_scale], poses to the joint limits.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct CalibrationOptions {
  int max_frames = 200;           ///< Calibration frames used (evenly spread), >= 1.
  bool estimate_scales = true;
  bool estimate_offsets = true;
  bool symmetric_scales = true;   ///< Left/right joints share one scale.
  double offset_stiffness = 0.1;  ///< k_j of markers without a stiffness of their own, >= 0.
  /// k_j by marker name, each finite and >= 0 (core::LoadMarkerSet reads them from the marker
  /// set's `stiffness` column); a marker not named gets offset_stiffness. A calibration setting,
  /// so it lives here and not in the model.
  std::map<std::string, double> marker_stiffness;
  double scale_stiffness = 0.1;   ///< c, >= 0.
  double min_scale = 0.5, max_scale = 2.0;
  /// Weak prior of each calibration pose's joint DOFs towards a standing pose (0 clamped into
  /// the limits), metres per radian (or per metre), >= 0; 0: none. It only decides what the
  /// markers cannot: an offset turned about a joint axis with the joint angle turned back in every
  /// frame (a head whose markers all sit on it, a hand with one marker) fits the data equally.
  double pose_stiffness = 0.0;
  /// A static trial (the joint range of CalibrationResult::joint_range_rad below
  /// static_joint_range_rad) cannot tell a marker offset from a bone length or a pose: it is
  /// solved as one frame (each marker at its mean position), with every offset stiffness at least
  /// static_offset_stiffness, so the offsets stay put and the marker distances set the scales.
  bool detect_static = true;
  /// Prior of the neutral trial's joint DOFs towards the standing pose (see the Calibrate
  /// overload with a neutral trial), metres per radian (or per metre), >= 0. Weak against its
  /// markers (a standing subject's knees a few degrees bent move the shank markers by centimetres),
  /// it decides what the moving frames leave open, whatever its size.
  double neutral_pose_stiffness = 0.1;
  double static_joint_range_rad = 0.1;  ///< About 6 degrees (IK noise on a standing trial: 2-4), > 0.
  double static_offset_stiffness = 1.0;  ///< >= 0.
  int max_iterations = 200;       ///< Of the joint solve.
  int num_threads = 1;
  /// Per-frame IK of the initial poses (core/fit/frame_ik.h); its loss is also put on the
  /// calibration's marker residuals.
  FrameIkOptions ik;

  bool IsValid(std::string* error) const;
};

/// One scale group: the joint offsets it scales, the factor found (relative to the model as
/// given) and L_g before and after (metres).
struct ScaleGroup {
  std::string name;  ///< Joint name, or "l_knee_flexion+r_knee_flexion" for a symmetric pair.
  std::vector<int> joints;
  double scale = 1;
  double length_before_m = 0, length_after_m = 0;
};

struct MarkerCalibration {
  std::string name;
  int observations = 0;  ///< In the calibration frames.
  Eigen::Vector3d p_BM_before = Eigen::Vector3d::Zero(), p_BM_after = Eigen::Vector3d::Zero();
  double change_m = 0;  ///< |p_BM_after - p_BM_before|
  double rms_before_m = 0, rms_after_m = 0;  ///< NaN when not observed.
};

struct CalibrationResult {
  std::vector<ScaleGroup> groups;
  std::vector<double> joint_scales;     ///< Per joint: factor of its offset (ScaleJointOffsets).
  std::vector<Eigen::Vector3d> p_BM;    ///< Final marker offsets, model marker order.
  std::vector<MarkerCalibration> markers;
  std::vector<int> frames;              ///< Calibration frames (indices into the observations).
  bool static_trial = false;            ///< Detected static: solved as one averaged frame.
  /// Over the initial IK poses: per joint, the range of its middle 90 % of frames; of those, the
  /// 90th percentile over the joints.
  double joint_range_rad = 0;
  int observations = 0;
  /// Marker RMS over the calibration observations with the IK poses of the model as given
  /// (before) and with the jointly solved poses and geometry (after); per-frame RMS averaged
  /// over the calibration frames (the metric OpenSim's IK reports).
  double rms_before_m = 0, rms_after_m = 0;
  double mean_frame_rms_before_m = 0, mean_frame_rms_after_m = 0;
  int iterations = 0;
  double seconds = 0;  ///< Whole calibration (IK start and joint solve).
  std::string termination;
};

/// Estimates the calibration from `observations` of `model`'s markers. Never aborts on
/// non-convergence (see result->termination). @returns false with a one-line error for invalid
/// options, observations that do not belong to the model, or no frame with 3 visible markers.
bool Calibrate(const kinematics::Model& model,
               const Observations& observations,
               const CalibrationOptions& options,
               CalibrationResult* result,
               std::string* error);

/// The same, solved together with `neutral`, a standing static trial of the same subject in the
/// neutral pose (empty: none, as above): its frames are averaged into one (each marker at its mean
/// in the base frame) whose joint DOFs are held towards the standing pose (0 clamped into the
/// limits) by neutral_pose_stiffness. This is the convention OpenSim's Scale tool places markers
/// by: what the moving frames cannot tell (a head band turned about the neck with the neck turned
/// back in every frame) is taken from the neutral pose. result->frames are of `observations`.
/// @returns false as above, or when `neutral` is not empty and does not belong to the model, has
/// no frame with 3 visible markers, or moves (the joint range of its IK poses, as for a static
/// trial, at least static_joint_range_rad).
bool Calibrate(const kinematics::Model& model,
               const Observations& observations,
               const Observations& neutral,
               const CalibrationOptions& options,
               CalibrationResult* result,
               std::string* error);

/// Applies the result's joint offset factors and marker offsets to `*model` (the model calibrated, or a copy
/// of it). All or nothing. @returns false with `error` when the sizes do not fit the model.
bool ApplyCalibration(const CalibrationResult& result, kinematics::Model* model, std::string* error);

/// Writes the report as JSON (scales per group, offset changes per marker in mm, marker RMS before
/// and after), atomically. `calibrated` is the model after ApplyCalibration.
bool WriteCalibrationReport(const std::string& path,
                            const kinematics::Model& calibrated,
                            const CalibrationResult& result,
                            std::string* error);

/// The calibrated model's files in `directory` (created if needed): model.urdf (WriteScaledUrdf)
/// and markerset.csv (WriteMarkerSet, its stiffness column from `marker_stiffness`, as
/// CalibrationOptions::marker_stiffness), then calibration.json. @returns false naming the file.
bool WriteCalibratedModel(const std::string& directory,
                          const kinematics::Model& calibrated,
                          const std::map<std::string, double>& marker_stiffness,
                          const CalibrationResult& result,
                          std::string* error);

}  // namespace wavefit::core
