#pragma once

// The targets of the robot stage (core/robot/robot_stage.h), made from a fit on a model scaled to
// the performer: the unscaled robot, a world frame N for it (floor at z = 0, +z up, optionally the
// first frame's root over the origin facing +x), the first fit's configuration moved into N with
// the root's path scaled by the robot's leg length over the scaled model's, and keypoints, the
// unscaled robot's body origins at that configuration.
//
// The root is mapped as p_N = X_NW' (g + s (p_W - g)) about the ground point g under the first
// frame's root (s = leg ratio): heights shrink with the legs, and strides with them, so a stance
// foot of the shorter robot lands where its own leg puts it. Then the root is lowered by the
// stance feet's robust height (EstimateGroundHeight) so that they start on z = 0.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/fit/model_files.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"
#include "residuals/contact_schedule.h"
#include "residuals/foot_contact.h"

namespace wavefit::core {

/// "kp_" + the body's link name: the keypoint marker of each body origin.
std::string KeypointName(const kinematics::Body& body);

/// `files` without the scales or the marker set, with one marker of weight `weight` at each
/// body's origin (KeypointName). @returns false with LoadModel's error.
bool LoadUnscaledRobot(const ModelFiles& files, double weight, kinematics::Model* robot, std::string* error);

/// How deep the lowest body origin hangs below the root at the home pose (m, along the root's z):
/// the leg length the root's height scales with.
double HomeLegLength(const kinematics::Model& model);

/// The feet and stances of the first fit, as its foot-contact term saw them (or the default
/// detection when it had none).
struct FirstStageContacts {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< The capture's up direction.
  double ground_m = 0;                            ///< Ground height along `up` (W), m.
  Eigen::Vector3d ground_velocity = Eigen::Vector3d::Zero();
  std::vector<residuals::Foot> feet;
  std::vector<std::vector<residuals::StanceInterval>> stances;  ///< Per foot.
  residuals::FootContactOptions options;  ///< The first term's, or the defaults.
  bool had_term = false;
  std::string warning;  ///< Why there are no feet ("" when there are).
};

struct RobotTargets {
  Eigen::Isometry3d X_NW = Eigen::Isometry3d::Identity();  ///< Capture world to N (before scaling).
  double leg_ratio = 1;
  Eigen::MatrixXd q;  ///< frames x DOFs: the start and joint targets of the robot, in N.
  Observations keypoints;  ///< The robot's body origins at q (its keypoint markers), N.
};

/// The targets of the frames' configurations `q1` (of the scaled model) for `robot`
/// (LoadUnscaledRobot). @param frame_times the frames' times (s).
RobotTargets MakeRobotTargets(const kinematics::Model& scaled,
                              const kinematics::Model& robot,
                              const Eigen::MatrixXd& q1,
                              const std::vector<double>& frame_times,
                              double frame_rate,
                              const FirstStageContacts& contacts,
                              bool start_at_origin);

/// The robot's keypoints at `q` (frames x DOFs) as observations of its keypoint markers.
Observations KeypointObservations(const kinematics::Model& robot,
                                  const Eigen::MatrixXd& q,
                                  const std::vector<double>& frame_times,
                                  double frame_rate);

}  // namespace wavefit::core
