#include "kinematics/marker_set.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>

namespace wavefit::kinematics {

bool AddMarkers(const std::vector<MarkerSpec>& markers,
                Model* model,
                std::string* error,
                int* failed_index) {
  Model result = *model;
  for (int i = 0; i < static_cast<int>(markers.size()); ++i) {
    const MarkerSpec& spec = markers[i];
    if (!AddMarker(spec.name, spec.link, spec.p_LM, spec.weight, &result, error)) {
      if (failed_index != nullptr) *failed_index = i;
      return false;
    }
  }
  *model = std::move(result);
  return true;
}

Bone BodyBone(const Model& model, int body) {
  constexpr double kSamePoint = 1e-4;  // m: chained 1-DOF joints of one anatomical joint
  const Eigen::Isometry3d& X_RB = model.body(body).X_RB;
  const Eigen::Vector3d p_RO = X_RB.translation();
  // Breadth-first over descendants; stop at the first depth holding an origin elsewhere.
  std::vector<int> level = {body};
  while (!level.empty()) {
    std::vector<int> next;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int found = 0;
    for (int b : level) {
      for (int j : model.body(b).child_joints) {
        const int child = model.joint(j).child_body;
        const Eigen::Vector3d p = model.body(child).X_RB.translation();
        if ((p - p_RO).norm() > kSamePoint) {
          sum += p;
          ++found;
        } else {
          next.push_back(child);
        }
      }
    }
    if (found > 0) return {X_RB.inverse() * (sum / found), false};
    level = std::move(next);
  }
  for (int a = model.body(body).parent; a >= 0; a = model.body(a).parent) {
    const Eigen::Vector3d p_RA = model.body(a).X_RB.translation();
    if ((p_RA - p_RO).norm() > kSamePoint) {
      return {X_RB.inverse() * (p_RO + 0.25 * (p_RO - p_RA)), true};
    }
  }
  return {Eigen::Vector3d::Zero(), true};
}

double DistanceFromBone(const Model& model, int body, const Eigen::Vector3d& p_BM) {
  const Eigen::Vector3d end = BodyBone(model, body).end;
  const double length2 = end.squaredNorm();
  if (length2 < 1e-12) return p_BM.norm();
  const double t = std::clamp(p_BM.dot(end) / length2, 0.0, 1.0);
  return (p_BM - t * end).norm();
}

std::vector<Eigen::Vector3d> SegmentCentres(const Model& model, const std::string& urdf_text) {
  std::vector<Eigen::Vector3d> centres(model.num_bodies());
  std::vector<Eigen::Vector3d> moment(model.num_bodies(), Eigen::Vector3d::Zero());
  std::vector<double> mass(model.num_bodies(), 0.0);
  if (!urdf_text.empty()) {
    console_bridge::noOutputHandler();
    const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(urdf_text);
    console_bridge::restorePreviousOutputHandler();
    std::vector<urdf::LinkSharedPtr> links;
    if (urdf != nullptr) urdf->getLinks(links);
    for (const urdf::LinkSharedPtr& link : links) {
      const LinkFrame* frame = model.FindLink(link->name);
      if (frame == nullptr || link->inertial == nullptr || !(link->inertial->mass > 0)) continue;
      const urdf::Vector3& p = link->inertial->origin.position;
      const Eigen::Vector3d p_LC(p.x, p.y, p.z);
      if (!p_LC.allFinite()) continue;
      const double scale = model.body_scales()[frame->body];
      const Eigen::Vector3d p_BC = frame->X_BL.linear() * (scale * p_LC) + frame->X_BL.translation();
      moment[frame->body] += link->inertial->mass * p_BC;
      mass[frame->body] += link->inertial->mass;
    }
  }
  for (int b = 0; b < model.num_bodies(); ++b) {
    centres[b] = mass[b] > 0 ? Eigen::Vector3d(moment[b] / mass[b]) : Eigen::Vector3d(0.5 * BodyBone(model, b).end);
  }
  return centres;
}

}  // namespace wavefit::kinematics
