#pragma once

// The robot stage: a fit on a model scaled to the performer, re-solved on the unscaled robot so
// that the motion is one the robot itself can execute. Its targets (core/robot/robot_targets.h)
// are the first fit's joint angles (the style, JointTrackingTerm) and keypoints, the robot's body
// origins at those angles with the root's path scaled by the leg length, in a world with the floor
// at z = 0. One solve in the first fit's basis (each window's), from its coefficients with the
// root moved, with the real robot's physics: the first fit's foot contact on its stances with the
// ground fixed at z = 0, self-collision on the robot's own shapes, and the first fit's position
// and velocity limit terms. No adaptive rounds: the basis already resolves the motion.

#include <string>
#include <utility>
#include <vector>

#include "core/fit/fit_options.h"
#include "core/fit/fit_result.h"
#include "core/fit/model_files.h"
#include "core/fit/observations.h"
#include "core/robot/robot_targets.h"
#include "kinematics/model.h"

namespace wavefit::core {

enum class RobotStageMode {
  kAuto,  ///< When the model is scaled (link scales or a uniform scale other than 1).
  kOn,    ///< Always (an unscaled model: the world frame and the robot's physics alone).
  kOff,
};
bool ParseRobotStageMode(const std::string& text, RobotStageMode* mode);
std::string RobotStageModeName(RobotStageMode mode);

struct RobotStageOptions {
  RobotStageMode mode = RobotStageMode::kAuto;
  /// The first frame's root over the origin of the world, facing +x.
  bool start_at_origin = false;
  /// Weight of each keypoint per frame, relative to a marker (m).
  double keypoint_weight = 1;
  /// Joint tracking weight per joint and frame, by group (rad; 1 weighs 1 rad like 1 m).
  double leg_weight = 0.01;
  double waist_weight = 1;
  double arm_weight = 1;
  double other_weight = 1;
  /// Ceres iterations of the solve; the start is already close.
  int max_iterations = 12;

  bool IsValid(std::string* error) const;
};

/// Does `options` run the stage for a model made from `files`?
bool RobotStageApplies(const RobotStageOptions& options, const ModelFiles& files);

/// "legs", "waist", "arms" or "other", from the joint's name.
std::string JointGroup(const std::string& joint_name);

/// How far the robot's motion is from the first fit's.
struct RobotFidelity {
  /// Joint-angle change RMS over frames and the group's joints, degrees, by group ("overall" last).
  std::vector<std::pair<std::string, double>> joint_rms_deg;
  double keypoint_rms_cm = 0;  ///< Keypoints (body origins) from their targets.
  double keypoint_max_cm = 0;
};

struct RobotStageResult {
  kinematics::Model robot;  ///< Unscaled, its markers the keypoints (LoadUnscaledRobot).
  RobotTargets targets;     ///< Keypoints are the robot's observations.
  FitOptions options;       ///< As solved: the robot's terms.
  FitResult fit;            ///< The motion the robot executes, in the world N.
  FirstStageContacts contacts;
  RobotFidelity fidelity;
  double cpu_seconds = 0;              ///< Of this stage (process CPU, every thread).
  double first_stage_cpu_seconds = 0;  ///< Process CPU before it (reading, first fit, analyses).
};

/// Runs the stage on the first fit `first` of `scaled` (made from `files`) to `observations`
/// with `first_options`. @returns false with a one-line error (the robot's files, a solve that
/// cannot start).
bool RunRobotStage(const ModelFiles& files,
                   const kinematics::Model& scaled,
                   const Observations& observations,
                   const FitOptions& first_options,
                   const FitResult& first,
                   const RobotStageOptions& options,
                   RobotStageResult* result,
                   std::string* error);

/// The fidelity of `second` (robot) to `first` (scaled model) at the frames.
RobotFidelity MeasureFidelity(const kinematics::Model& robot,
                              const Eigen::MatrixXd& first_q,
                              const Eigen::MatrixXd& second_q,
                              const Observations& keypoints);

}  // namespace wavefit::core
