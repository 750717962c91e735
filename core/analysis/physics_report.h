#pragma once

// How physical a fitted motion is (report.json's "physics" section), measured the same way
// whether the physical terms were on or not, so a before/after is one table:
//   * per stance (residuals/contact_schedule.h; relative to a treadmill's moving ground; the foot-contact term's schedule or detection
//     when it ran, else the default detection), the foot's slide: the largest horizontal path
//     length of one of its contact points over the stance's frames where that point is within
//     `contact_tolerance` of the ground, m; and the mean over stances;
//   * the worst ground penetration of a contact point at any frame, and the worst floating of
//     a foot during stance (its lowest contact point above the ground), m;
//   * the worst self-penetration of link capsules (residuals/self_collision.h) on the output
//     grid, m, and the pair of links;
//   * velocity-limit (URDF) and acceleration-limit violations on the output grid: count, worst
//     excess, joint.
// The ground is the foot-contact term's (term parameter "foot_contact/ground_m"), else the given
// one, else estimated from the fitted motion (residuals::EstimateGroundHeight) as the term
// starts from.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "kinematics/model.h"
#include "residuals/foot_contact.h"
#include "residuals/observations.h"
#include "residuals/self_collision.h"

namespace wavefit::core {

struct StanceSlide {
  std::string foot;
  double start_s = 0, end_s = 0;
  double slide_m = 0;
};

struct PhysicsReport {
  std::string feet_error;  ///< Why there are no contact statistics ("" when there are).
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< The world's up direction used.
  /// The ground's velocity (m/s; a treadmill's belt): slides are measured relative to it.
  Eigen::Vector3d ground_velocity = Eigen::Vector3d::Zero();
  double ground_height_m = 0;
  std::string ground_source;  ///< "foot_contact", "given" or "estimated".
  std::vector<StanceSlide> stances;
  double mean_slide_m = 0, worst_slide_m = 0;
  double worst_penetration_m = 0;         ///< >= 0
  double worst_stance_floating_m = 0;     ///< >= 0
  int capsules = 0, capsule_pairs = 0;
  double worst_self_penetration_m = 0;    ///< >= 0
  std::string self_penetration_links[2];  ///< "" when none penetrate
  int velocity_violations = 0;
  double worst_velocity_excess = 0;  ///< rad/s (m/s)
  std::string worst_velocity_joint;
  double acceleration_limit = 0;  ///< rad/s^2; 0: none given (no acceleration statistics)
  int acceleration_violations = 0;
  double worst_acceleration_excess = 0;
  std::string worst_acceleration_joint;
};

struct PhysicsReportOptions {
  residuals::FootContactOptions contact;  ///< The term's when it ran.
  residuals::SelfCollisionOptions collision;
  double contact_tolerance = 0.02;  ///< m
  double acceleration_limit = 0;    ///< rad/s^2; 0: none
};

/// @param frames_q q at the observations' frames (rows), @param q, qd, qdd on the output grid.
PhysicsReport ComputePhysicsReport(const kinematics::Model& model,
                                   const residuals::Observations& observations,
                                   const Eigen::MatrixXd& frames_q,
                                   const Eigen::MatrixXd& q,
                                   const Eigen::MatrixXd& qd,
                                   const Eigen::MatrixXd& qdd,
                                   const std::map<std::string, std::vector<double>>& term_parameters,
                                   const PhysicsReportOptions& options);

/// One line for the fit's output: "physics: slide mean 0.8 cm (12 stances), penetration 3.1 mm,
/// ...".
std::string PhysicsSummaryLine(const PhysicsReport& report);

/// The summary line of the physics section of a report.json written by WriteFitOutputs
/// (core/pipeline/fit_report.h). @returns "" when the file has none.
std::string ReadPhysicsSummary(const std::string& report_json_path);

}  // namespace wavefit::core
