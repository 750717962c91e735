#include "kinematics/collision_shapes.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>

#include "core/io/read_file.h"

namespace wavefit::kinematics {

const char* ShapeTypeName(ShapeType type) {
  switch (type) {
    case ShapeType::kBox:
      return "box";
    case ShapeType::kCylinder:
      return "cylinder";
    case ShapeType::kSphere:
      return "sphere";
  }
  return "?";
}

namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  return X;
}

bool ValidLength(double value) { return std::isfinite(value) && value >= 0; }

}  // namespace

bool LoadCollisionShapesString(const std::string& xml,
                               const std::string& source_name,
                               const Model& model,
                               std::vector<CollisionShape>* shapes,
                               std::string* error) {
  shapes->clear();
  urdf::ModelInterfaceSharedPtr urdf;
  {
    // LoadUrdf has already reported this file's warnings; a second parse stays quiet.
    console_bridge::noOutputHandler();
    urdf = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
  }
  if (urdf == nullptr) {
    *error = source_name + ": invalid URDF";
    return false;
  }
  std::vector<urdf::LinkSharedPtr> links;
  urdf->getLinks(links);
  for (const urdf::LinkSharedPtr& link : links) {
    const LinkFrame* frame = model.FindLink(link->name);
    if (frame == nullptr) continue;
    for (const urdf::CollisionSharedPtr& collision : link->collision_array) {
      if (collision == nullptr || collision->geometry == nullptr) continue;
      CollisionShape shape;
      shape.body = frame->body;
      shape.link = link->name;
      // The body's scale (kinematics/scaling.h) stretches its geometry like its joint origins.
      const double scale = model.body_scales().empty() ? 1.0 : model.body_scales()[frame->body];
      Eigen::Isometry3d X_LS = ToIsometry(collision->origin);
      X_LS.translation() *= scale;
      shape.X_BS = frame->X_BL * X_LS;
      const urdf::Geometry& geometry = *collision->geometry;
      bool valid = true;
      if (geometry.type == urdf::Geometry::BOX) {
        const auto& box = static_cast<const urdf::Box&>(geometry);
        shape.type = ShapeType::kBox;
        shape.size << box.dim.x, box.dim.y, box.dim.z;
        valid = ValidLength(box.dim.x) && ValidLength(box.dim.y) && ValidLength(box.dim.z);
      } else if (geometry.type == urdf::Geometry::CYLINDER) {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
        shape.type = ShapeType::kCylinder;
        shape.radius = cylinder.radius;
        shape.length = cylinder.length;
        valid = ValidLength(cylinder.radius) && ValidLength(cylinder.length);
      } else if (geometry.type == urdf::Geometry::SPHERE) {
        shape.type = ShapeType::kSphere;
        shape.radius = static_cast<const urdf::Sphere&>(geometry).radius;
        valid = ValidLength(shape.radius);
      } else {
        continue;  // meshes
      }
      shape.size *= scale;
      shape.radius *= scale;
      shape.length *= scale;
      if (!valid || !shape.X_BS.matrix().allFinite()) {
        *error = source_name + ": link '" + link->name + "': collision " + ShapeTypeName(shape.type) +
                 " with a negative or non-finite dimension or origin";
        return false;
      }
      shapes->push_back(shape);
    }
  }
  return true;
}

bool LoadCollisionShapes(const std::string& path,
                         const Model& model,
                         std::vector<CollisionShape>* shapes,
                         std::string* error) {
  std::string text;
  if (!io::ReadTextFile(path, &text, error)) return false;
  return LoadCollisionShapesString(text, path, model, shapes, error);
}

}  // namespace wavefit::kinematics
