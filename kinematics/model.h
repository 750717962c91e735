#pragma once

// The kinematic model of a performer or robot (paper eq. 1): a floating base g(r, d) and a tree of
// bodies connected by 1-DOF joints written as twists,
//
//   p_WM = h_j(r, d, theta) = g(r, d) exp(theta_i1 xi_i1) ... exp(theta_in xi_in) G_j y_j,
//
// where G_j is the home pose (q = 0) of the body carrying marker j and y_j = p_BM its offset in
// that body. Units: metres, radians, kilograms. The model is immutable once loaded (LoadUrdf,
// AddMarkers, ApplyScales); per-evaluation buffers live in ModelData
// (kinematics/forward_kinematics.h), so one const Model can be shared by many threads.
//
// Frames (Drake monogram notation): W world, R root (the floating base body, the URDF root link),
// B a body, P a joint's parent body, M a marker, L a URDF link.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <unordered_map>
#include <vector>

namespace wavefit::kinematics {

namespace internal {
struct ModelAccess;
}  // namespace internal

enum class JointType { kRevolute, kContinuous, kPrismatic };

/// "revolute", "continuous" or "prismatic".
const char* JointTypeName(JointType type);

/// Limits as given in the URDF <limit> element (rad or m, rad/s or m/s, N m or N).
struct JointLimits {
  bool has_position = false;
  double lower = 0, upper = 0;
  bool has_velocity = false;
  double velocity = 0;
  bool has_effort = false;
  double effort = 0;
};

/// A marker fixed on a body: p_BM in metres, body frame (after scaling). `weight` >= 0 scales
/// its residual.
struct Marker {
  std::string name;
  int body = -1;
  Eigen::Vector3d p_BM = Eigen::Vector3d::Zero();
  double weight = 1.0;
};

/// A rigid body: one URDF link plus every link attached to it by fixed joints (merged).
struct Body {
  std::string name;  ///< URDF name of the link that carries the body frame.
  int parent = -1;   ///< Parent body, -1 for the root.
  int joint = -1;    ///< Joint connecting it to its parent, -1 for the root.
  int depth = 0;     ///< Movable joints between it and the root.
  std::vector<int> child_joints;
  Eigen::Isometry3d X_RB = Eigen::Isometry3d::Identity();  ///< Home pose in the root frame, q = 0.
  double mass = 0;  ///< Sum of the masses of its links (0 when the URDF gives none).
  std::vector<std::string> merged_links;  ///< Links merged into it by fixed joints.
};

/// A movable 1-DOF joint. Its frame coincides with its child body's frame (URDF convention).
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  int parent_body = -1;
  int child_body = -1;
  int dof = -1;  ///< Index into q.
  /// Pose of the child body in the parent body at theta = 0 (URDF origin, composed with the
  /// fixed joints merged on the way, scaled).
  Eigen::Isometry3d X_PC = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< Unit axis in the child (joint) frame.
  /// Twist xi = (v, w) in the root frame at q = 0 (Murray, Li & Sastry): revolute w = axis,
  /// v = -w x p (p a point on the axis); prismatic w = 0, v = axis.
  Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();
  JointLimits limits;
};

/// Where a URDF link sits: the body it was merged into and its pose there (identity for a link
/// that carries its own body).
struct LinkFrame {
  int body = -1;
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();
};

class Model {
 public:
  Model() = default;

  const std::string& name() const { return name_; }
  /// The file the model came from (for messages), "" for a model built from a string.
  const std::string& source() const { return source_; }

  /// 6 + num_joints(): q = (base_rx, base_ry, base_rz, base_x, base_y, base_z, theta_0, ...).
  int num_dofs() const { return 6 + num_joints(); }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  int num_markers() const { return static_cast<int>(markers_.size()); }

  /// base_rx, base_ry, base_rz (rotation vector of the base, rad), base_x, base_y, base_z (m),
  /// then the movable joints by URDF name in depth-first tree order, a link's child joints in
  /// the order of their <joint> elements in the file. Joint i has DOF 6 + i; body 0 is the root
  /// and body i + 1 is the child of joint i, so every parent precedes its children.
  const std::vector<std::string>& dof_names() const { return dof_names_; }
  /// -1 if absent.
  int FindDof(const std::string& name) const;
  /// Limits of a DOF; the six base DOFs have none.
  const JointLimits& dof_limits(int dof) const;

  const std::vector<Body>& bodies() const { return bodies_; }
  const Body& body(int b) const { return bodies_.at(b); }
  const std::vector<Joint>& joints() const { return joints_; }
  const Joint& joint(int j) const { return joints_.at(j); }
  /// Body index of a URDF link, -1 if absent; a link merged by a fixed joint maps to the body it
  /// was merged into.
  int FindBody(const std::string& link_name) const;
  /// Body and pose of any URDF link (merged or not); nullptr if absent.
  const LinkFrame* FindLink(const std::string& link_name) const;
  /// -1 if absent.
  int FindJoint(const std::string& joint_name) const;

  const std::vector<Marker>& markers() const { return markers_; }
  /// -1 if absent.
  int FindMarker(const std::string& name) const;
  /// Sorted DOFs marker `marker` depends on: 0..5, then the DOFs of the joints on the path from
  /// its body to the root. Columns of ModelData::J_pWM_q[marker] follow this order.
  const std::vector<int>& marker_dofs(int marker) const { return marker_dofs_.at(marker); }

  /// A partition of 0..num_dofs()-1 for the solver's parameter blocks: {0..5} (base) first, then
  /// each maximal unbranched run of movable joints (a joint continues its parent joint's chain
  /// when its parent body has exactly one child joint), in DOF order, each chain sorted.
  const std::vector<std::vector<int>>& dof_chains() const { return dof_chains_; }

  /// Number of movable joints on the longest root-to-leaf path.
  int tree_depth() const { return tree_depth_; }
  /// Sum of the link masses in kg; has_mass() is false when the URDF gives no <inertial>.
  double total_mass() const { return total_mass_; }
  bool has_mass() const { return has_mass_; }

  /// Current scale of each body's geometry relative to the file (1 after loading; see
  /// ApplyScales in kinematics/scaling.h).
  const std::vector<double>& body_scales() const { return body_scales_; }

 private:
  friend struct internal::ModelAccess;

  std::string name_, source_;
  std::vector<Body> bodies_;
  std::vector<Joint> joints_;
  std::vector<Marker> markers_;
  std::vector<std::string> dof_names_;
  std::vector<std::vector<int>> marker_dofs_;
  std::vector<std::vector<int>> dof_chains_;
  std::unordered_map<std::string, LinkFrame> links_;
  std::unordered_map<std::string, int> joint_index_, marker_index_, dof_index_;
  int tree_depth_ = 0;
  double total_mass_ = 0;
  bool has_mass_ = false;

  // Geometry as loaded (unscaled): ApplyScales rescales from these, so scales never compound
  // and markers added after scaling are scaled too.
  std::vector<Eigen::Vector3d> p_PC_file_;                      // per joint
  std::vector<Eigen::Vector3d> p_BM_file_;                      // per marker
  std::unordered_map<std::string, Eigen::Vector3d> p_BL_file_;  // per link
  std::vector<double> body_scales_;
};

/// Per-thread scratch and results for one Model, filled by the algorithms of
/// kinematics/forward_kinematics.h. Cheap to reuse across frames; create one per
/// thread (the Model is shared, const).
struct ModelData {
  explicit ModelData(const Model& model);

  /// Pose of every body in the world, after ForwardKinematics.
  std::vector<Eigen::Isometry3d> X_WB;
  /// Every marker's position in the world (m), after ForwardKinematics.
  std::vector<Eigen::Vector3d> p_WM;
  /// Per joint, after ForwardKinematics: its unit axis in the world (rotation axis or sliding
  /// direction) and its origin (a point on the axis) in the world.
  std::vector<Eigen::Vector3d> axis_W;
  std::vector<Eigen::Vector3d> p_WJ;
  /// Per marker, after MarkerJacobians: d p_WM / d q restricted to model.marker_dofs(j),
  /// 3 x marker_dofs(j).size(), columns in marker_dofs(j) order (the first six are the base).
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> J_pWM_q;
  /// R = Exp(r) and the right Jacobian J_r(r) of the base rotation, after ForwardKinematics.
  Eigen::Matrix3d R_WR = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d J_r = Eigen::Matrix3d::Identity();
};

/// Adds one marker on URDF link `link` at p_LM (link frame, metres, before scaling); a link
/// merged into a body by fixed joints is re-expressed in that body's frame. The current body
/// scales apply. @returns false with `error` when the link is unknown, the name is empty or
/// already used, p_LM is not finite or the weight is negative or not finite.
bool AddMarker(const std::string& name,
               const std::string& link,
               const Eigen::Vector3d& p_LM,
               double weight,
               Model* model,
               std::string* error);

}  // namespace wavefit::kinematics
