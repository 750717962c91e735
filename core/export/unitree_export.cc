#include "core/export/unitree_export.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <glog/logging.h>
#include <sstream>

#include "core/io/atomic_file.h"

namespace wavefit::core {

bool ParseQuaternionOrder(const std::string& name, QuaternionOrder* order) {
  if (name == "xyzw") *order = QuaternionOrder::kXyzw;
  else if (name == "wxyz") *order = QuaternionOrder::kWxyz;
  else return false;
  return true;
}

Eigen::Vector4d QuaternionXyzwFromRotationVector(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  // sin(a/2)/a -> 1/2 as a -> 0; the series keeps small rotations exact.
  const double k = angle < 1e-8 ? 0.5 - angle * angle / 48 : std::sin(0.5 * angle) / angle;
  return Eigen::Vector4d(k * r.x(), k * r.y(), k * r.z(), std::cos(0.5 * angle));
}

Eigen::Vector3d RotationVectorFromQuaternionXyzw(const Eigen::Vector4d& xyzw) {
  Eigen::Quaterniond quaternion(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  quaternion.normalize();
  const Eigen::AngleAxisd angle_axis(quaternion);
  double angle = angle_axis.angle();
  Eigen::Vector3d axis = angle_axis.axis();
  if (angle > M_PI) {
    angle = 2 * M_PI - angle;
    axis = -axis;
  }
  return angle * axis;
}

bool WriteUnitreeCsv(const std::string& path,
                     const kinematics::Model& model,
                     const Eigen::MatrixXd& q,
                     std::string* error,
                     QuaternionOrder order) {
  CHECK_EQ(q.cols(), model.num_dofs()) << "WriteUnitreeCsv: one column per DOF";
  std::string text;
  text.reserve(static_cast<size_t>(q.rows()) * q.cols() * 12);
  char buffer[32];
  for (Eigen::Index k = 0; k < q.rows(); ++k) {
    const Eigen::Vector4d xyzw = QuaternionXyzwFromRotationVector(q.row(k).head<3>().transpose());
    const Eigen::Vector4d quaternion =
        order == QuaternionOrder::kXyzw ? xyzw : Eigen::Vector4d(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
    Eigen::VectorXd row(7 + model.num_joints());
    row << q(k, 3), q(k, 4), q(k, 5), quaternion, q.row(k).tail(model.num_joints()).transpose();
    for (Eigen::Index i = 0; i < row.size(); ++i) {
      std::snprintf(buffer, sizeof(buffer), "%s%.9g", i ? "," : "", row[i]);
      text += buffer;
    }
    text += '\n';
  }
  return io::WriteFileAtomically(path, text, error);
}

bool ReadUnitreeCsv(const std::string& path, Eigen::MatrixXd* rows, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::vector<std::vector<double>> values;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) {
      char* end = nullptr;
      const double value = std::strtod(field.c_str(), &end);
      if (field.empty() || *end != '\0') {
        *error = path + ":" + std::to_string(number) + ": bad number '" + field + "'";
        return false;
      }
      row.push_back(value);
    }
    if (!values.empty() && row.size() != values.front().size()) {
      *error = path + ":" + std::to_string(number) + ": " + std::to_string(row.size()) + " values, expected " +
               std::to_string(values.front().size());
      return false;
    }
    values.push_back(std::move(row));
  }
  rows->resize(static_cast<Eigen::Index>(values.size()), values.empty() ? 0 : values.front().size());
  for (size_t k = 0; k < values.size(); ++k) {
    for (size_t i = 0; i < values[k].size(); ++i) (*rows)(k, i) = values[k][i];
  }
  return true;
}

}  // namespace wavefit::core
