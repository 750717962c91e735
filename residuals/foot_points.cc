#include "residuals/foot_contact.h"

#include <algorithm>
#include <limits>
#include <utility>

// Where a foot touches the ground: its collision spheres, else the soles of its boxes, else
// points under its markers.

namespace wavefit::residuals {
namespace {

// Below the lowest foot marker's centre: its radius (CMU markers are 14 mm) and the sole.
constexpr double kMarkerToSole = 0.01;

bool IsHeelMarker(const std::string& name) {
  return name.find("HEE") != std::string::npos || name.find("Heel") != std::string::npos ||
         name.find("heel") != std::string::npos;
}

// A foot without spheres whose sole is a box (a robot's foot plate, as the H1's): the four
// corners of the box's face lowest along the body's vertical `up_B` touch the ground, as the
// simulator's box does.
void AddBoxSoles(const std::vector<kinematics::CollisionShape>& shapes, int body, const Eigen::Vector3d& up_B,
                 std::vector<ContactPoint>* points) {
  for (const kinematics::CollisionShape& shape : shapes) {
    if (shape.body != body || shape.type != kinematics::ShapeType::kBox) continue;
    std::vector<std::pair<double, Eigen::Vector3d>> corners;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d local(((c & 1) ? 0.5 : -0.5) * shape.size.x(), ((c & 2) ? 0.5 : -0.5) * shape.size.y(),
                                  ((c & 4) ? 0.5 : -0.5) * shape.size.z());
      const Eigen::Vector3d p_B = shape.X_BS * local;
      corners.emplace_back(up_B.dot(p_B), p_B);
    }
    std::stable_sort(corners.begin(), corners.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (int c = 0; c < 4; ++c) points->push_back({corners[c].second, 0.0});
  }
}

}  // namespace

bool FindFeet(const kinematics::Model& model,
              const std::vector<kinematics::CollisionShape>& shapes,
              const std::vector<std::string>& foot_links,
              std::vector<Foot>* feet,
              std::string* error) {
  std::vector<std::string> links = foot_links;
  auto add_body = [&](int body) {
    const std::string& name = model.body(body).name;
    if (std::find(links.begin(), links.end(), name) == links.end()) links.push_back(name);
  };
  if (links.empty()) {
    for (const kinematics::Marker& marker : model.markers())
      if (IsHeelMarker(marker.name)) add_body(marker.body);
  }
  if (links.empty()) {
    // Spheres on leaf bodies: a robot's soles (spheres elsewhere, on a torso, are not feet).
    for (const kinematics::CollisionShape& shape : shapes) {
      if (shape.type != kinematics::ShapeType::kSphere) continue;
      bool leaf = true;
      for (const kinematics::Body& body : model.bodies()) leaf &= body.parent != shape.body;
      if (leaf) add_body(shape.body);
    }
  }
  if (links.empty()) {
    *error = "no feet: the model has no heel markers nor collision spheres on leaf links (name the foot links)";
    return false;
  }
  feet->clear();
  for (const std::string& link : links) {
    Foot foot;
    foot.link = link;
    foot.body = model.FindBody(link);
    if (foot.body < 0) {
      *error = "foot link '" + link + "' is not in the model";
      return false;
    }
    for (const kinematics::CollisionShape& shape : shapes) {
      if (shape.body == foot.body && shape.type == kinematics::ShapeType::kSphere)
        foot.points.push_back({shape.X_BS.translation(), shape.radius});
    }
    // The body's vertical at the home pose (the root frame's z, which is up there).
    const Eigen::Vector3d up_B = model.body(foot.body).X_RB.linear().transpose() * Eigen::Vector3d::UnitZ();
    if (foot.points.empty()) AddBoxSoles(shapes, foot.body, up_B, &foot.points);
    for (int m = 0; m < model.num_markers(); ++m)
      if (model.markers()[m].body == foot.body) foot.markers.push_back(m);
    if (foot.points.empty() && !foot.markers.empty()) {
      double lowest = std::numeric_limits<double>::infinity();
      for (int m : foot.markers) lowest = std::min(lowest, up_B.dot(model.markers()[m].p_BM));
      for (int m : foot.markers) {
        const Eigen::Vector3d& p = model.markers()[m].p_BM;
        foot.points.push_back({p - (up_B.dot(p) - lowest + kMarkerToSole) * up_B, 0.0});
      }
    }
    if (foot.points.empty()) {
      *error = "foot link '" + link + "' has neither collision spheres nor markers";
      return false;
    }
    feet->push_back(std::move(foot));
  }
  return true;
}

}  // namespace wavefit::residuals
