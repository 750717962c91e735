#include "core/analysis/physics_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "kinematics/forward_kinematics.h"

namespace wavefit::core {

namespace {

using BodyPoses = std::vector<std::vector<Eigen::Isometry3d>>;  // [frame][body]: X_WB

// The ground height: the foot-contact term's, the given one, or estimated from the stances.
void GroundHeight(const std::map<std::string, std::vector<double>>& term_parameters,
                  const PhysicsReportOptions& options,
                  const std::vector<residuals::Foot>& feet,
                  const std::vector<std::vector<residuals::StanceInterval>>& stances,
                  const BodyPoses& X_WB,
                  const Eigen::Vector3d& up,
                  PhysicsReport* report) {
  const auto term_ground = term_parameters.find("foot_contact/ground_m");
  if (term_ground != term_parameters.end() && term_ground->second.size() == 1) {
    report->ground_height_m = term_ground->second[0];
    report->ground_source = "foot_contact";
  } else if (std::isfinite(options.contact.ground_height)) {
    report->ground_height_m = options.contact.ground_height;
    report->ground_source = "given";
  } else {
    report->ground_height_m = residuals::EstimateGroundHeight(
        feet, stances, [&](int frame, int body) { return X_WB[frame][body]; }, up);
    report->ground_source = "estimated";
    if (!std::isfinite(report->ground_height_m)) report->ground_height_m = 0;
  }
}

// The longest path one of the foot's contact points slides while down in a stance, m.
double StanceSlide(const residuals::Observations& observations,
                   const PhysicsReportOptions& options,
                   const residuals::Foot& foot,
                   const residuals::StanceInterval& stance,
                   const BodyPoses& X_WB,
                   const Eigen::Matrix3d& U,
                   const PhysicsReport& report) {
  const double g = report.ground_height_m;
  double slide = 0;
  for (const residuals::ContactPoint& point : foot.points) {
    double path = 0;
    bool previous_down = false;
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    for (int k = stance.first; k <= stance.last; ++k) {
      // Relative to the ground, which a treadmill moves.
      const double t = observations.times[k] - observations.times[stance.first];
      const Eigen::Vector3d p = U * (X_WB[k][foot.body] * point.p_BP - t * report.ground_velocity);
      const bool down = p.z() - point.radius - g <= options.contact_tolerance;
      if (down && previous_down) path += (p - previous).head<2>().norm();
      previous_down = down;
      previous = p;
    }
    slide = std::max(slide, path);
  }
  return slide;
}

// Contact at the frames: the ground, each foot's penetration, and each stance's slide and
// floating.
void ReportContact(const kinematics::Model& model,
                   const residuals::Observations& observations,
                   const Eigen::MatrixXd& frames_q,
                   const std::map<std::string, std::vector<double>>& term_parameters,
                   const PhysicsReportOptions& options,
                   kinematics::ModelData* data,
                   PhysicsReport* report) {
  const int frames = static_cast<int>(frames_q.rows());
  BodyPoses X_WB(frames);
  std::vector<Eigen::Matrix3d> R_WR(frames);
  for (int k = 0; k < frames; ++k) {
    kinematics::ForwardKinematics(model, frames_q.row(k).transpose(), data);
    X_WB[k] = data->X_WB;
    R_WR[k] = data->X_WB[0].linear();
  }
  const Eigen::Vector3d up =
      options.contact.up.norm() > 0 ? options.contact.up.normalized() : residuals::WorldUp(R_WR);
  const Eigen::Matrix3d U = residuals::UpFrame(up);
  report->up = up;
  std::vector<residuals::Foot> feet;
  std::vector<std::vector<residuals::StanceInterval>> stances;
  if (!residuals::ResolveFootContact(model,
                                     observations,
                                     options.contact,
                                     up,
                                     &feet,
                                     &report->ground_velocity,
                                     &stances,
                                     &report->feet_error)) {
    return;
  }
  GroundHeight(term_parameters, options, feet, stances, X_WB, up, report);
  const double g = report->ground_height_m;
  for (size_t f = 0; f < feet.size(); ++f) {
    const residuals::Foot& foot = feet[f];
    for (int k = 0; k < frames; ++k) {
      report->worst_penetration_m =
          std::max(report->worst_penetration_m, g - residuals::LowestContactHeight(foot, X_WB[k][foot.body], up));
    }
    for (const residuals::StanceInterval& stance : stances[f]) {
      if (stance.last >= frames) continue;
      const double slide = StanceSlide(observations, options, foot, stance, X_WB, U, *report);
      for (int k = stance.first; k <= stance.last; ++k) {
        report->worst_stance_floating_m = std::max(
            report->worst_stance_floating_m, residuals::LowestContactHeight(foot, X_WB[k][foot.body], up) - g);
      }
      report->stances.push_back({foot.link, observations.times[stance.first], observations.times[stance.last], slide});
      report->worst_slide_m = std::max(report->worst_slide_m, slide);
      report->mean_slide_m += slide;
    }
  }
  if (!report->stances.empty()) report->mean_slide_m /= report->stances.size();
  report->worst_penetration_m = std::max(0.0, report->worst_penetration_m);
}

// Self-collision on the output grid.
void ReportSelfCollision(const kinematics::Model& model,
                         const Eigen::MatrixXd& q,
                         const PhysicsReportOptions& options,
                         kinematics::ModelData* data,
                         PhysicsReport* report) {
  std::vector<residuals::Capsule> capsules;
  std::string capsule_error;
  if (!residuals::LoadCapsules(model, "", options.collision.radius, &capsules, &capsule_error)) return;
  const auto pairs = residuals::CollisionPairs(model, capsules, options.collision.excluded);
  report->capsules = static_cast<int>(capsules.size());
  report->capsule_pairs = static_cast<int>(pairs.size());
  for (int k = 0; k < q.rows() && !pairs.empty(); ++k) {
    kinematics::ForwardKinematics(model, q.row(k).transpose(), data);
    for (const auto& [i, j] : pairs) {
      const residuals::Capsule& a = capsules[i];
      const residuals::Capsule& b = capsules[j];
      const double depth = residuals::CapsulePenetration(a, b, data->X_WB[a.body], data->X_WB[b.body]);
      if (depth > report->worst_self_penetration_m) {
        report->worst_self_penetration_m = depth;
        report->self_penetration_links[0] = model.body(a.body).name;
        report->self_penetration_links[1] = model.body(b.body).name;
      }
    }
  }
}

// Counts a value over its limit by `excess` (> 0 only), keeping the worst and its joint.
void CountExcess(double excess, const std::string& joint, int* violations, double* worst, std::string* worst_joint) {
  if (!(excess > 0)) return;
  ++*violations;
  if (excess > *worst) {
    *worst = excess;
    *worst_joint = joint;
  }
}

// Joint velocity and acceleration limits on the output grid.
void ReportRateLimits(const kinematics::Model& model,
                      const Eigen::MatrixXd& qd,
                      const Eigen::MatrixXd& qdd,
                      const PhysicsReportOptions& options,
                      PhysicsReport* report) {
  report->acceleration_limit = options.acceleration_limit;
  for (int dof = 6; dof < model.num_dofs(); ++dof) {
    const kinematics::JointLimits& limits = model.dof_limits(dof);
    const std::string& joint = model.dof_names()[dof];
    for (int k = 0; k < qd.rows(); ++k) {
      if (limits.has_velocity && limits.velocity > 0) {
        CountExcess(std::abs(qd(k, dof)) - limits.velocity,
                    joint,
                    &report->velocity_violations,
                    &report->worst_velocity_excess,
                    &report->worst_velocity_joint);
      }
      if (options.acceleration_limit > 0 && k < qdd.rows()) {
        CountExcess(std::abs(qdd(k, dof)) - options.acceleration_limit,
                    joint,
                    &report->acceleration_violations,
                    &report->worst_acceleration_excess,
                    &report->worst_acceleration_joint);
      }
    }
  }
}

}  // namespace

PhysicsReport ComputePhysicsReport(const kinematics::Model& model,
                                   const residuals::Observations& observations,
                                   const Eigen::MatrixXd& frames_q,
                                   const Eigen::MatrixXd& q,
                                   const Eigen::MatrixXd& qd,
                                   const Eigen::MatrixXd& qdd,
                                   const std::map<std::string, std::vector<double>>& term_parameters,
                                   const PhysicsReportOptions& options) {
  PhysicsReport report;
  kinematics::ModelData data(model);
  ReportContact(model, observations, frames_q, term_parameters, options, &data, &report);
  ReportSelfCollision(model, q, options, &data, &report);
  ReportRateLimits(model, qd, qdd, options, &report);
  return report;
}

std::string PhysicsSummaryLine(const PhysicsReport& report) {
  char line[512];
  std::string contact;
  if (report.feet_error.empty()) {
    std::snprintf(line,
                  sizeof(line),
                  "foot slide mean %.2f cm, worst %.2f cm (%zu stances), ground penetration %.1f mm, "
                  "stance floating %.1f mm",
                  100 * report.mean_slide_m,
                  100 * report.worst_slide_m,
                  report.stances.size(),
                  1000 * report.worst_penetration_m,
                  1000 * report.worst_stance_floating_m);
    contact = line;
  } else {
    contact = "no foot contact statistics (" + report.feet_error + ")";
  }
  std::string self = "self-penetration none";
  if (report.worst_self_penetration_m > 0) {
    std::snprintf(line,
                  sizeof(line),
                  "self-penetration %.1f mm (%s, %s)",
                  1000 * report.worst_self_penetration_m,
                  report.self_penetration_links[0].c_str(),
                  report.self_penetration_links[1].c_str());
    self = line;
  }
  std::snprintf(line,
                sizeof(line),
                "velocity-limit violations %d",
                report.velocity_violations);
  std::string limits = line;
  if (report.velocity_violations > 0)
    limits += " (worst +" + std::to_string(report.worst_velocity_excess).substr(0, 5) + " rad/s, " +
              report.worst_velocity_joint + ")";
  if (report.acceleration_limit > 0)
    limits += ", acceleration-limit violations " + std::to_string(report.acceleration_violations);
  return "physics: " + contact + ", " + self + ", " + limits;
}

std::string ReadPhysicsSummary(const std::string& report_json_path) {
  std::ifstream file(report_json_path);
  const nlohmann::json report = nlohmann::json::parse(file, nullptr, /*allow_exceptions=*/false);
  if (report.is_discarded() || !report.contains("physics")) return "";
  const nlohmann::json& physics = report["physics"];
  return physics.contains("summary") && physics["summary"].is_string()
             ? physics["summary"].get<std::string>()
             : "";
}

}  // namespace wavefit::core
