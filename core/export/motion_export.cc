#include "core/export/motion_export.h"

#include <glog/logging.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/io/npz_writer.h"
#include "kinematics/body_velocity.h"
#include "kinematics/forward_kinematics.h"

namespace wavefit::core {

bool ParseExportList(const std::string& list, std::vector<ExportFormat>* formats, std::string* bad) {
  formats->clear();
  if (list.empty() || list == "none") return true;
  std::stringstream fields(list);
  std::string name;
  while (std::getline(fields, name, ',')) {
    ExportFormat format;
    if (name == "unitree_csv") format = ExportFormat::kUnitreeCsv;
    else if (name == "mjlab_npz") format = ExportFormat::kMjlabNpz;
    else if (name == "opensim_mot") format = ExportFormat::kOpensimMot;
    else {
      *bad = name;
      return false;
    }
    if (std::find(formats->begin(), formats->end(), format) == formats->end()) formats->push_back(format);
  }
  // "a," has an empty last name, which getline does not return.
  if (list.back() == ',') {
    *bad = "";
    return false;
  }
  return true;
}

bool ParseBodyOrder(const std::string& name, BodyOrder* order) {
  if (name == "depth_first") *order = BodyOrder::kDepthFirst;
  else if (name == "breadth_first") *order = BodyOrder::kBreadthFirst;
  else return false;
  return true;
}

const char* ExportFileName(ExportFormat format) {
  switch (format) {
    case ExportFormat::kUnitreeCsv: return "unitree.csv";
    case ExportFormat::kMjlabNpz: return "motion.npz";
    case ExportFormat::kOpensimMot: return "coordinates.mot";
  }
  return "";
}

std::vector<int> OrderedBodies(const kinematics::Model& model, BodyOrder order) {
  std::vector<int> bodies;
  bodies.reserve(model.num_bodies());
  if (order == BodyOrder::kDepthFirst) {
    for (int b = 0; b < model.num_bodies(); ++b) bodies.push_back(b);
    return bodies;
  }
  std::deque<int> queue = {0};
  while (!queue.empty()) {
    const int b = queue.front();
    queue.pop_front();
    bodies.push_back(b);
    for (int joint : model.body(b).child_joints) queue.push_back(model.joint(joint).child_body);
  }
  CHECK_EQ(static_cast<int>(bodies.size()), model.num_bodies()) << "the body tree is not connected";
  return bodies;
}

bool CheckExportRate(const ExportOptions& options, double rate, std::string* error) {
  const bool npz = std::find(options.formats.begin(), options.formats.end(), ExportFormat::kMjlabNpz) !=
                   options.formats.end();
  if (npz && !(std::isfinite(rate) && rate >= 1 && std::abs(rate - std::round(rate)) < 1e-9)) {
    char text[160];
    std::snprintf(text, sizeof(text), "mjlab_npz stores a whole fps; the output rate is %.9g Hz (set --rate)", rate);
    *error = text;
    return false;
  }
  return true;
}

bool WriteMjlabNpz(const std::string& path,
                   const kinematics::Model& model,
                   long long fps,
                   const Eigen::MatrixXd& q,
                   const Eigen::MatrixXd& qdot,
                   BodyOrder body_order,
                   std::string* error) {
  CHECK_EQ(q.cols(), model.num_dofs()) << "WriteMjlabNpz: one column per DOF";
  CHECK(q.rows() == qdot.rows() && q.cols() == qdot.cols()) << "WriteMjlabNpz: q and qdot differ in size";
  const std::int64_t T = q.rows(), J = model.num_joints(), B = model.num_bodies();
  const std::vector<int> bodies = OrderedBodies(model, body_order);
  std::vector<double> joint_pos(T * J), joint_vel(T * J);
  std::vector<double> body_pos(T * B * 3), body_quat(T * B * 4), body_lin_vel(T * B * 3), body_ang_vel(T * B * 3);
  kinematics::ModelData data(model);
  std::vector<Eigen::Vector3d> v_WB, w_WB;
  std::vector<Eigen::Quaterniond> previous(B);
  for (std::int64_t k = 0; k < T; ++k) {
    const Eigen::VectorXd q_k = q.row(k).transpose(), qdot_k = qdot.row(k).transpose();
    for (std::int64_t j = 0; j < J; ++j) {
      joint_pos[k * J + j] = q_k[6 + j];
      joint_vel[k * J + j] = qdot_k[6 + j];
    }
    kinematics::ForwardKinematics(model, q_k, &data);
    kinematics::BodyVelocities(model, data, q_k, qdot_k, &v_WB, &w_WB);
    for (std::int64_t i = 0; i < B; ++i) {
      const int b = bodies[i];
      Eigen::Quaterniond quaternion(data.X_WB[b].linear());
      // q and -q are the same rotation: keep each body's sequence continuous, which
      // interpolating and differentiating readers assume.
      if (k > 0 && quaternion.dot(previous[i]) < 0) quaternion.coeffs() *= -1;
      previous[i] = quaternion;
      const Eigen::Vector3d p_WB = data.X_WB[b].translation();
      const std::int64_t at3 = (k * B + i) * 3, at4 = (k * B + i) * 4;
      for (int c = 0; c < 3; ++c) {
        body_pos[at3 + c] = p_WB[c];
        body_lin_vel[at3 + c] = v_WB[b][c];
        body_ang_vel[at3 + c] = w_WB[b][c];
      }
      body_quat[at4] = quaternion.w();
      body_quat[at4 + 1] = quaternion.x();
      body_quat[at4 + 2] = quaternion.y();
      body_quat[at4 + 3] = quaternion.z();
    }
  }
  std::vector<std::string> joint_names(model.dof_names().begin() + 6, model.dof_names().end()), body_names;
  for (int b : bodies) body_names.push_back(model.body(b).name);
  const std::vector<io::NpyArray> arrays = {
      io::NpyInt64("fps", {1}, {fps}),
      io::NpyFloat32("joint_pos", {T, J}, joint_pos),
      io::NpyFloat32("joint_vel", {T, J}, joint_vel),
      io::NpyFloat32("body_pos_w", {T, B, 3}, body_pos),
      io::NpyFloat32("body_quat_w", {T, B, 4}, body_quat),
      io::NpyFloat32("body_lin_vel_w", {T, B, 3}, body_lin_vel),
      io::NpyFloat32("body_ang_vel_w", {T, B, 3}, body_ang_vel),
      io::NpyUnicode("joint_names", joint_names),
      io::NpyUnicode("body_names", body_names)};
  return io::WriteNpz(path, arrays, error);
}

bool WriteOpensimMot(const std::string& path,
                     const kinematics::Model& model,
                     const std::vector<double>& times,
                     const Eigen::MatrixXd& q,
                     std::string* error) {
  CHECK_EQ(q.cols(), model.num_dofs()) << "WriteOpensimMot: one column per DOF";
  CHECK_EQ(q.rows(), static_cast<Eigen::Index>(times.size())) << "WriteOpensimMot: one row per time";
  std::vector<double> to_output(model.num_dofs(), 180.0 / M_PI);
  for (int d = 3; d < 6; ++d) to_output[d] = 1;
  for (int j = 0; j < model.num_joints(); ++j) {
    if (model.joint(j).type == kinematics::JointType::kPrismatic) to_output[6 + j] = 1;
  }
  io::AtomicFile file(path);
  std::ostringstream& out = file.stream();
  // OpenSim reads the name line, key=value lines and free description lines up to endheader.
  out << "coordinates\n"
      << "version=1\n"
      << "nRows=" << times.size() << "\n"
      << "nColumns=" << 1 + model.num_dofs() << "\n"
      << "inDegrees=yes\n"
      << "Joint angles in degrees. base_rx base_ry base_rz: the components of the base rotation vector"
         " (axis times angle) in degrees. base_x base_y base_z and prismatic joints: metres.\n"
      << "endheader\n"
      << "time";
  for (const std::string& name : model.dof_names()) out << '\t' << name;
  out << '\n';
  char buffer[32];
  for (size_t k = 0; k < times.size(); ++k) {
    std::snprintf(buffer, sizeof(buffer), "%.9g", times[k]);
    out << buffer;
    for (int d = 0; d < model.num_dofs(); ++d) {
      std::snprintf(buffer, sizeof(buffer), "\t%.9g", q(k, d) * to_output[d]);
      out << buffer;
    }
    out << '\n';
  }
  return file.Commit(error);
}

bool WriteExports(const std::string& directory,
                  const kinematics::Model& model,
                  const std::vector<double>& times,
                  double rate,
                  const Eigen::MatrixXd& q,
                  const Eigen::MatrixXd& qdot,
                  const ExportOptions& options,
                  std::string* error) {
  for (ExportFormat format : options.formats) {
    const std::string path = directory + "/" + ExportFileName(format);
    bool ok = true;
    switch (format) {
      case ExportFormat::kUnitreeCsv:
        ok = WriteUnitreeCsv(path, model, q, error, options.quat_order);
        break;
      case ExportFormat::kMjlabNpz:
        if (!CheckExportRate(options, rate, error)) {
          *error = path + ": " + *error;
          return false;
        }
        ok = WriteMjlabNpz(path, model, std::llround(rate), q, qdot, options.body_order, error);
        break;
      case ExportFormat::kOpensimMot:
        ok = WriteOpensimMot(path, model, times, q, error);
        break;
    }
    if (!ok) return false;
  }
  return true;
}

}  // namespace wavefit::core
