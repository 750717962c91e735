#include "kinematics/model.h"

#include <algorithm>
#include <cmath>

#include "kinematics/internal/model_access.h"

namespace wavefit::kinematics {
namespace {

const JointLimits kNoLimits;

template <typename Map>
int Lookup(const Map& map, const std::string& key) {
  auto it = map.find(key);
  return it == map.end() ? -1 : it->second;
}

}  // namespace

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
  }
  return "unknown";
}

int Model::FindDof(const std::string& name) const { return Lookup(dof_index_, name); }

const JointLimits& Model::dof_limits(int dof) const {
  if (dof < 6) return kNoLimits;
  return joints_.at(dof - 6).limits;
}

int Model::FindBody(const std::string& link_name) const {
  const LinkFrame* link = FindLink(link_name);
  return link == nullptr ? -1 : link->body;
}

const LinkFrame* Model::FindLink(const std::string& link_name) const {
  auto it = links_.find(link_name);
  return it == links_.end() ? nullptr : &it->second;
}

int Model::FindJoint(const std::string& joint_name) const {
  return Lookup(joint_index_, joint_name);
}

int Model::FindMarker(const std::string& name) const { return Lookup(marker_index_, name); }

bool AddMarker(const std::string& name,
               const std::string& link,
               const Eigen::Vector3d& p_LM,
               double weight,
               Model* model,
               std::string* error) {
  if (name.empty()) {
    *error = "empty marker name";
    return false;
  }
  if (model->FindMarker(name) >= 0) {
    *error = "duplicate marker '" + name + "'";
    return false;
  }
  const LinkFrame* frame = model->FindLink(link);
  if (frame == nullptr) {
    *error = "unknown link '" + link + "' for marker '" + name + "'";
    return false;
  }
  if (!p_LM.allFinite()) {
    *error = "marker '" + name + "' has a non-finite offset";
    return false;
  }
  if (!std::isfinite(weight) || weight < 0) {
    *error = "marker '" + name + "' has a negative or non-finite weight";
    return false;
  }
  // Re-express in the body frame using the file (unscaled) pose of the link in its body.
  Eigen::Isometry3d X_BL_file = frame->X_BL;
  auto file_it = internal::ModelAccess::p_BL_file(model).find(link);
  if (file_it != internal::ModelAccess::p_BL_file(model).end()) {
    X_BL_file.translation() = file_it->second;
  }
  internal::ModelAccess::AddMarkerInBody(name, frame->body, X_BL_file * p_LM, weight, model);
  return true;
}

namespace internal {

void ModelAccess::Finalize(Model* m) {
  const int num_joints = static_cast<int>(m->joints_.size());
  m->dof_names_ = {"base_rx", "base_ry", "base_rz", "base_x", "base_y", "base_z"};
  m->dof_index_.clear();
  m->joint_index_.clear();
  for (Body& body : m->bodies_) body.child_joints.clear();
  m->tree_depth_ = 0;
  for (int j = 0; j < num_joints; ++j) {
    Joint& joint = m->joints_[j];
    joint.dof = 6 + j;
    m->dof_names_.push_back(joint.name);
    m->joint_index_[joint.name] = j;
    Body& child = m->bodies_[joint.child_body];
    child.parent = joint.parent_body;
    child.joint = j;
    child.depth = m->bodies_[joint.parent_body].depth + 1;
    m->tree_depth_ = std::max(m->tree_depth_, child.depth);
    m->bodies_[joint.parent_body].child_joints.push_back(j);
  }
  for (int d = 0; d < static_cast<int>(m->dof_names_.size()); ++d) {
    m->dof_index_[m->dof_names_[d]] = d;
  }

  m->dof_chains_.assign(1, {0, 1, 2, 3, 4, 5});
  std::vector<int> chain_of_joint(num_joints, -1);
  for (int j = 0; j < num_joints; ++j) {
    const int parent = m->joints_[j].parent_body;
    const Body& parent_body = m->bodies_[parent];
    if (parent != 0 && parent_body.child_joints.size() == 1) {
      chain_of_joint[j] = chain_of_joint[parent_body.joint];
      m->dof_chains_[chain_of_joint[j]].push_back(6 + j);
    } else {
      chain_of_joint[j] = static_cast<int>(m->dof_chains_.size());
      m->dof_chains_.push_back({6 + j});
    }
  }
  for (auto& chain : m->dof_chains_) std::sort(chain.begin(), chain.end());

  SetBodyScales(std::vector<double>(m->bodies_.size(), 1.0), m);
}

void ModelAccess::SetBodyScales(const std::vector<double>& scales, Model* m) {
  m->body_scales_ = scales;
  for (size_t j = 0; j < m->joints_.size(); ++j) {
    Joint& joint = m->joints_[j];
    joint.X_PC.translation() = scales[joint.parent_body] * m->p_PC_file_[j];
  }
  for (auto& [link, frame] : m->links_) {
    frame.X_BL.translation() = scales[frame.body] * m->p_BL_file_.at(link);
  }
  for (size_t k = 0; k < m->markers_.size(); ++k) {
    m->markers_[k].p_BM = scales[m->markers_[k].body] * m->p_BM_file_[k];
  }
  // Home poses and twists in the root frame (eq. 1 at q = 0). Parents precede children.
  if (!m->bodies_.empty()) m->bodies_[0].X_RB = Eigen::Isometry3d::Identity();
  for (Joint& joint : m->joints_) {
    const Eigen::Isometry3d X_RC = m->bodies_[joint.parent_body].X_RB * joint.X_PC;
    m->bodies_[joint.child_body].X_RB = X_RC;
    const Eigen::Vector3d axis_R = X_RC.linear() * joint.axis;
    if (joint.type == JointType::kPrismatic) {
      joint.xi << axis_R, Eigen::Vector3d::Zero();
    } else {
      joint.xi << -axis_R.cross(X_RC.translation()), axis_R;
    }
  }
}

void ModelAccess::AddMarkerInBody(
    const std::string& name, int body, const Eigen::Vector3d& p_BM_file, double weight, Model* m) {
  Marker marker;
  marker.name = name;
  marker.body = body;
  const double scale = body < static_cast<int>(m->body_scales_.size()) ? m->body_scales_[body] : 1;
  marker.p_BM = scale * p_BM_file;
  marker.weight = weight;
  m->marker_index_[name] = static_cast<int>(m->markers_.size());
  m->markers_.push_back(marker);
  m->p_BM_file_.push_back(p_BM_file);
  std::vector<int> dofs = {0, 1, 2, 3, 4, 5};
  for (int b = body; b > 0; b = m->bodies_[b].parent) dofs.push_back(6 + m->bodies_[b].joint);
  std::sort(dofs.begin(), dofs.end());
  m->marker_dofs_.push_back(std::move(dofs));
}

}  // namespace internal
}  // namespace wavefit::kinematics
