#pragma once

// The motion files robot-learning and biomechanics tools read, written from samples of a fitted
// trajectory (rows = output times, columns = model DOFs: base_rx..base_z, then the joints):
//
// - unitree_csv -> unitree.csv (core/export/unitree_export.h), quaternion xyzw or wxyz.
// - mjlab_npz -> motion.npz, the BeyondMimic / mjlab motion file (numpy.load without
//   allow_pickle): fps int64 (1,); joint_pos, joint_vel float32 (T, J) in the model's joint
//   order (the URDF's, DOFs 6...); body_pos_w (T, B, 3) m and body_quat_w (T, B, 4) wxyz, the
//   pose of each body frame in the world; body_lin_vel_w (m/s, of the body origin) and
//   body_ang_vel_w (rad/s), (T, B, 3), world frame, from the trajectory's analytic first
//   derivative (kinematics/body_velocity.h); all float32; joint_names (J,) and body_names (B,)
//   as fixed-width unicode. Bodies are the model's (links merged by fixed joints count as one,
//   named by the link carrying the frame), body 0 the root, in depth-first (the model's, as
//   MuJoCo orders bodies) or breadth-first order (nearer Isaac Lab's; a reader should still
//   match bodies by body_names). The joints stay in the model's order either way.
// - opensim_mot -> coordinates.mot, OpenSim's motion file: the header (name, version=1, nRows,
//   nColumns, inDegrees=yes, endheader), then time and one tab-separated column per DOF; angles
//   in degrees, the base rotation as its rotation vector's components in degrees (base_rx,
//   base_ry, base_rz), translations (base_x, base_y, base_z, prismatic joints) in metres.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/export/unitree_export.h"
#include "kinematics/model.h"

namespace wavefit::core {

enum class ExportFormat { kUnitreeCsv, kMjlabNpz, kOpensimMot };
enum class BodyOrder { kDepthFirst, kBreadthFirst };

struct ExportOptions {
  std::vector<ExportFormat> formats;  ///< Each written once, in this order.
  QuaternionOrder quat_order = QuaternionOrder::kXyzw;  ///< unitree_csv's quaternion.
  BodyOrder body_order = BodyOrder::kDepthFirst;        ///< mjlab_npz's bodies.
};

/// Comma-separated names (unitree_csv, mjlab_npz, opensim_mot); "" and "none" give none; a
/// repeated name counts once. @returns false with `bad` the first unknown name.
bool ParseExportList(const std::string& list, std::vector<ExportFormat>* formats, std::string* bad);
/// "depth_first" or "breadth_first"; false for another name.
bool ParseBodyOrder(const std::string& name, BodyOrder* order);
/// The file written for a format, inside the output directory.
const char* ExportFileName(ExportFormat format);

/// Body indices in the requested order; breadth-first visits each body's children in the
/// order of their joints.
std::vector<int> OrderedBodies(const kinematics::Model& model, BodyOrder order);

/// mjlab_npz stores an integer fps: @returns false with `error` when it is requested and `rate`
/// (Hz, of the samples) is not a whole number.
bool CheckExportRate(const ExportOptions& options, double rate, std::string* error);

/// Writes motion.npz (see above) from positions `q` and velocities `qdot` (T x num_dofs) at
/// `fps` Hz, atomically. @returns false with a one-line error naming `path`.
bool WriteMjlabNpz(const std::string& path,
                   const kinematics::Model& model,
                   long long fps,
                   const Eigen::MatrixXd& q,
                   const Eigen::MatrixXd& qdot,
                   BodyOrder body_order,
                   std::string* error);

/// Writes coordinates.mot (see above), atomically. @returns false with a one-line error naming
/// `path`.
bool WriteOpensimMot(const std::string& path,
                     const kinematics::Model& model,
                     const std::vector<double>& times,
                     const Eigen::MatrixXd& q,
                     std::string* error);

/// Writes every requested export into `directory` from samples at `times` (`rate` Hz).
/// @returns false with a one-line error naming the file.
bool WriteExports(const std::string& directory,
                  const kinematics::Model& model,
                  const std::vector<double>& times,
                  double rate,
                  const Eigen::MatrixXd& q,
                  const Eigen::MatrixXd& qdot,
                  const ExportOptions& options,
                  std::string* error);

}  // namespace wavefit::core
