#include "kinematics/urdf_loader.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include "core/io/read_file.h"
#include "kinematics/internal/model_access.h"

namespace wavefit::kinematics {
namespace {

using internal::ModelAccess;

// urdfdom reports problems through console_bridge's process-wide output handler. Capture them
// (serialised, since the handler is global) so errors can be returned as one line instead of
// being printed.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text,
           console_bridge::LogLevel level,
           const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      errors.push_back(text);
    } else if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      warnings.push_back(text);
    }
  }
  std::vector<std::string> errors, warnings;
};

std::mutex& ConsoleMutex() {
  static std::mutex mutex;
  return mutex;
}

std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  return X;
}

class UrdfBuilder {
 public:
  UrdfBuilder(const std::string& source,
              const UrdfOptions& options,
              const std::unordered_map<std::string, int>& joint_order,
              Model* model,
              std::vector<std::string>* warnings)
      : source_(source),
        options_(options),
        joint_order_(joint_order),
        model_(model),
        warnings_(warnings) {}

  bool Build(const urdf::ModelInterface& urdf, std::string* error) {
    urdf::LinkConstSharedPtr root = urdf.getRoot();
    if (root == nullptr) return Fail("no root link", error);
    if (options_.drop_floating_root_joint && root->child_joints.size() == 1 &&
        root->child_joints[0]->type == urdf::Joint::FLOATING) {
      Warn("dropped floating joint '" + root->child_joints[0]->name + "' from root link '" +
           root->name + "': link '" + root->child_links[0]->name + "' is the floating base");
      root = root->child_links[0];
    }
    ModelAccess::name(model_) = urdf.getName();
    Body root_body;
    root_body.name = root->name;
    ModelAccess::bodies(model_).push_back(root_body);
    if (!AddLink(*root, 0, Eigen::Isometry3d::Identity(), error)) return false;
    if (!Visit(*root, 0, Eigen::Isometry3d::Identity(), error)) return false;
    ModelAccess::Finalize(model_);
    return true;
  }

 private:
  bool Fail(const std::string& message, std::string* error) const {
    *error = source_ + ": " + message;
    return false;
  }
  void Warn(const std::string& message) const {
    if (warnings_ != nullptr) warnings_->push_back(source_ + ": " + message);
  }

  bool AddLink(const urdf::Link& link, int body, const Eigen::Isometry3d& X_BL, std::string*) {
    LinkFrame frame;
    frame.body = body;
    frame.X_BL = X_BL;
    ModelAccess::links(model_)[link.name] = frame;
    ModelAccess::p_BL_file(model_)[link.name] = X_BL.translation();
    Body& b = ModelAccess::bodies(model_)[body];
    if (link.name != b.name) b.merged_links.push_back(link.name);
    if (link.inertial != nullptr) {
      b.mass += link.inertial->mass;
      ModelAccess::total_mass(model_) += link.inertial->mass;
      ModelAccess::has_mass(model_) = true;
    }
    return true;
  }

  // Depth-first over the child joints of `link` (carried by `body` at X_BL), in file order.
  bool Visit(const urdf::Link& link, int body, const Eigen::Isometry3d& X_BL, std::string* error) {
    std::vector<size_t> order(link.child_joints.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto rank = [&](size_t i) {
      auto it = joint_order_.find(link.child_joints[i]->name);
      return it == joint_order_.end() ? 1 << 30 : it->second;
    };
    std::stable_sort(
        order.begin(), order.end(), [&](size_t a, size_t b) { return rank(a) < rank(b); });
    for (size_t i : order) {
      const urdf::Joint& uj = *link.child_joints[i];
      const urdf::Link& child = *link.child_links[i];
      const Eigen::Isometry3d X_BC = X_BL * ToIsometry(uj.parent_to_joint_origin_transform);
      if (uj.type == urdf::Joint::FIXED) {
        if (uj.mimic != nullptr) Warn("ignored <mimic> on fixed joint '" + uj.name + "'");
        if (!AddLink(child, body, X_BC, error)) return false;
        if (!Visit(child, body, X_BC, error)) return false;
        continue;
      }
      Joint joint;
      joint.name = uj.name;
      switch (uj.type) {
        case urdf::Joint::REVOLUTE:
          joint.type = JointType::kRevolute;
          break;
        case urdf::Joint::CONTINUOUS:
          joint.type = JointType::kContinuous;
          break;
        case urdf::Joint::PRISMATIC:
          joint.type = JointType::kPrismatic;
          break;
        case urdf::Joint::FLOATING:
          return Fail("joint '" + uj.name +
                          "' is floating: only the root link may float (6-DOF joints inside the "
                          "tree are not supported)",
                      error);
        case urdf::Joint::PLANAR:
          return Fail("joint '" + uj.name + "' is planar: planar joints are not supported", error);
        default:
          return Fail("joint '" + uj.name + "' has an unknown type", error);
      }
      if (uj.mimic != nullptr) {
        if (options_.mimic == UrdfOptions::Mimic::kError) {
          return Fail("joint '" + uj.name + "' mimics '" + uj.mimic->joint_name +
                          "': coupled joints are not supported",
                      error);
        }
        Warn("ignored <mimic> on joint '" + uj.name + "': treated as an independent DOF");
      }
      Eigen::Vector3d axis(uj.axis.x, uj.axis.y, uj.axis.z);
      if (!axis.allFinite() || axis.norm() < 1e-12) {
        return Fail("joint '" + uj.name + "' has a zero axis", error);
      }
      joint.axis = axis.normalized();
      if (uj.limits != nullptr) {
        JointLimits& l = joint.limits;
        // urdfdom requires effort and velocity whenever <limit> is present.
        l.has_velocity = true;
        l.velocity = uj.limits->velocity;
        l.has_effort = true;
        l.effort = uj.limits->effort;
        if (joint.type != JointType::kContinuous) {
          l.has_position = true;
          l.lower = uj.limits->lower;
          l.upper = uj.limits->upper;
          if (!(l.lower <= l.upper)) {
            std::ostringstream message;
            message << "joint '" << uj.name << "' has lower limit " << l.lower << " > upper limit "
                    << l.upper;
            return Fail(message.str(), error);
          }
          if (l.lower == l.upper) {
            Warn("joint '" + uj.name + "' has an empty position range [" + std::to_string(l.lower) +
                 ", " + std::to_string(l.upper) + "]");
          }
        }
      }
      const int child_body = static_cast<int>(ModelAccess::bodies(model_).size());
      joint.parent_body = body;
      joint.child_body = child_body;
      joint.X_PC = X_BC;
      ModelAccess::joints(model_).push_back(joint);
      ModelAccess::p_PC_file(model_).push_back(X_BC.translation());
      Body child_body_data;
      child_body_data.name = child.name;
      child_body_data.parent = body;
      ModelAccess::bodies(model_).push_back(child_body_data);
      if (!AddLink(child, child_body, Eigen::Isometry3d::Identity(), error)) return false;
      if (!Visit(child, child_body, Eigen::Isometry3d::Identity(), error)) return false;
    }
    return true;
  }

  const std::string& source_;
  const UrdfOptions& options_;
  const std::unordered_map<std::string, int>& joint_order_;
  Model* model_;
  std::vector<std::string>* warnings_;
};

}  // namespace

bool LoadUrdfString(const std::string& xml,
                    const std::string& source_name,
                    const UrdfOptions& options,
                    Model* model,
                    std::string* error,
                    std::vector<std::string>* warnings) {
  std::string options_error;
  if (!options.IsValid(&options_error)) {
    *error = source_name + ": " + options_error;
    return false;
  }
  // Syntax first (urdfdom does not say where the XML is broken), and the order of the <joint>
  // elements, which fixes the DOF order (urdfdom keeps joints in a name-sorted map).
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    const std::string where =
        doc.ErrorRow() > 0 ? source_name + ":" + std::to_string(doc.ErrorRow()) : source_name;
    *error = where + ": XML error: " + doc.ErrorDesc();
    return false;
  }
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    *error = source_name + ": not a URDF file (no <robot> root element)";
    return false;
  }
  std::unordered_map<std::string, int> joint_order;
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e != nullptr;
       e = e->NextSiblingElement("joint")) {
    const char* name = e->Attribute("name");
    if (name != nullptr) joint_order.emplace(name, static_cast<int>(joint_order.size()));
  }

  urdf::ModelInterfaceSharedPtr urdf;
  CapturingHandler handler;
  {
    std::lock_guard<std::mutex> lock(ConsoleMutex());
    console_bridge::useOutputHandler(&handler);
    urdf = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
  }
  if (urdf == nullptr) {
    std::string message = "invalid URDF";
    if (!handler.errors.empty()) {
      message += ": " + OneLine(handler.errors.front());
      if (handler.errors.size() > 1) message += " (" + OneLine(handler.errors.back()) + ")";
    }
    *error = source_name + ": " + message;
    return false;
  }
  if (warnings != nullptr) {
    // urdfdom repeats some warnings (materials are resolved twice); report each once.
    std::vector<std::string> seen;
    for (const std::string& w : handler.warnings) {
      const std::string line = source_name + ": " + OneLine(w);
      if (std::find(seen.begin(), seen.end(), line) != seen.end()) continue;
      seen.push_back(line);
      warnings->push_back(line);
    }
  }
  *model = Model();
  ModelAccess::source(model) = source_name;
  UrdfBuilder builder(source_name, options, joint_order, model, warnings);
  return builder.Build(*urdf, error);
}

bool LoadUrdf(const std::string& path,
              const UrdfOptions& options,
              Model* model,
              std::string* error,
              std::vector<std::string>* warnings) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    *error = path + ": is a directory, not a URDF file";
    return false;
  }
  std::string text;
  if (!io::ReadTextFile(path, &text, error)) return false;
  return LoadUrdfString(text, path, options, model, error, warnings);
}

bool LoadUrdf(const std::string& path, Model* model, std::string* error) {
  return LoadUrdf(path, UrdfOptions(), model, error, nullptr);
}

}  // namespace wavefit::kinematics
