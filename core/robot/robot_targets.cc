#include "core/robot/robot_targets.h"

#include <algorithm>
#include <cmath>

#include "core/fit/initial_guess.h"
#include "kinematics/collision_shapes.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/so3.h"

namespace wavefit::core {
namespace {

// The world transform of the robot: the capture's up onto +z, the ground onto z = 0, and with
// `start_at_origin` the first root over the origin, its forward (x) axis along +x.
Eigen::Isometry3d WorldTransform(const Eigen::MatrixXd& q1, const FirstStageContacts& contacts, bool start_at_origin) {
  const Eigen::Vector3d up = contacts.up.normalized();
  const Eigen::Matrix3d R_NW = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d X_NW = Eigen::Isometry3d::Identity();
  X_NW.linear() = R_NW;
  X_NW.translation() = -R_NW * (contacts.ground_m * up);
  if (!start_at_origin || q1.rows() == 0) return X_NW;
  const Eigen::Vector3d p_N0 = X_NW * Eigen::Vector3d(q1.row(0).segment<3>(3).transpose());
  const Eigen::Vector3d x_N0 = R_NW * kinematics::ExpSO3(q1.row(0).head<3>().transpose()) * Eigen::Vector3d::UnitX();
  const double heading = std::atan2(x_N0.y(), x_N0.x());
  Eigen::Isometry3d X_ON = Eigen::Isometry3d::Identity();
  X_ON.linear() = Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_ON.translation() = -(X_ON.linear() * Eigen::Vector3d(p_N0.x(), p_N0.y(), 0));
  return X_ON * X_NW;
}

std::vector<residuals::Foot> RobotFeet(const kinematics::Model& robot, const FirstStageContacts& contacts) {
  std::vector<residuals::Foot> feet;
  std::vector<std::string> links;
  for (const residuals::Foot& foot : contacts.feet) links.push_back(foot.link);
  if (links.empty()) return feet;
  std::vector<kinematics::CollisionShape> shapes;
  std::string error;
  const std::string& path = contacts.options.urdf_path.empty() ? robot.source() : contacts.options.urdf_path;
  if (path.size() > 5 && path.compare(path.size() - 5, 5, ".urdf") == 0) {
    kinematics::LoadCollisionShapes(path, robot, &shapes, &error);
  }
  if (!residuals::FindFeet(robot, shapes, links, &feet, &error)) feet.clear();
  return feet;
}

}  // namespace

std::string KeypointName(const kinematics::Body& body) { return "kp_" + body.name; }

bool LoadUnscaledRobot(const ModelFiles& files, double weight, kinematics::Model* robot, std::string* error) {
  ModelFiles unscaled = files;
  unscaled.scale = 1;
  unscaled.link_scales.clear();
  unscaled.markerset.clear();
  if (!LoadModel(unscaled, robot, nullptr, error)) return false;
  for (const kinematics::Body& body : robot->bodies()) {
    if (!kinematics::AddMarker(KeypointName(body), body.name, Eigen::Vector3d::Zero(), weight, robot, error)) {
      return false;
    }
  }
  return true;
}

double HomeLegLength(const kinematics::Model& model) {
  double lowest = 0;
  for (const kinematics::Body& body : model.bodies()) lowest = std::min(lowest, body.X_RB.translation().z());
  return -lowest;
}

Observations KeypointObservations(const kinematics::Model& robot,
                                  const Eigen::MatrixXd& q,
                                  const std::vector<double>& frame_times,
                                  double frame_rate) {
  Observations keypoints;
  keypoints.times = frame_times;
  keypoints.rate = frame_rate;
  keypoints.num_model_markers = robot.num_markers();
  kinematics::ModelData data(robot);
  for (int k = 0; k < q.rows(); ++k) {
    keypoints.frame_begin.push_back(static_cast<int>(keypoints.list.size()));
    kinematics::ForwardKinematics(robot, q.row(k).transpose(), &data);
    for (int j = 0; j < robot.num_markers(); ++j) keypoints.list.push_back({k, j, data.p_WM[j], 1.0});
  }
  keypoints.frame_begin.push_back(static_cast<int>(keypoints.list.size()));
  return keypoints;
}

RobotTargets MakeRobotTargets(const kinematics::Model& scaled,
                              const kinematics::Model& robot,
                              const Eigen::MatrixXd& q1,
                              const std::vector<double>& frame_times,
                              double frame_rate,
                              const FirstStageContacts& contacts,
                              bool start_at_origin) {
  RobotTargets targets;
  const double scaled_leg = HomeLegLength(scaled);
  targets.leg_ratio = scaled_leg > 0 ? HomeLegLength(robot) / scaled_leg : 1.0;
  targets.X_NW = WorldTransform(q1, contacts, start_at_origin);
  targets.q = q1;
  const double s = targets.leg_ratio;
  Eigen::Vector3d g_N = Eigen::Vector3d::Zero();
  if (q1.rows() > 0) g_N = targets.X_NW * Eigen::Vector3d(q1.row(0).segment<3>(3).transpose());
  g_N.z() = 0;
  Eigen::Vector3d reference = q1.rows() > 0 ? Eigen::Vector3d(q1.row(0).head<3>().transpose()) : Eigen::Vector3d::Zero();
  for (int k = 0; k < q1.rows(); ++k) {
    const Eigen::Vector3d p_N = targets.X_NW * Eigen::Vector3d(q1.row(k).segment<3>(3).transpose());
    const Eigen::Matrix3d R_N = targets.X_NW.linear() * kinematics::ExpSO3(q1.row(k).head<3>().transpose());
    const Eigen::Vector3d r_N = UnwrappedRotationVector(R_N, reference);
    reference = r_N;
    targets.q.row(k).head<3>() = r_N.transpose();
    targets.q.row(k).segment<3>(3) = (g_N + s * (p_N - g_N)).transpose();
  }
  // The stance feet of the shorter legs start on the floor.
  const std::vector<residuals::Foot> feet = RobotFeet(robot, contacts);
  if (!feet.empty() && feet.size() == contacts.stances.size()) {
    std::vector<std::vector<Eigen::Isometry3d>> X_WB(targets.q.rows());
    kinematics::ModelData data(robot);
    for (int k = 0; k < targets.q.rows(); ++k) {
      kinematics::ForwardKinematics(robot, targets.q.row(k).transpose(), &data);
      X_WB[k] = data.X_WB;
    }
    const double height = residuals::EstimateGroundHeight(
        feet, contacts.stances, [&](int frame, int body) { return X_WB[frame][body]; }, Eigen::Vector3d::UnitZ());
    if (std::isfinite(height)) targets.q.col(5).array() -= height;
  }
  targets.keypoints = KeypointObservations(robot, targets.q, frame_times, frame_rate);
  return targets;
}

}  // namespace wavefit::core
