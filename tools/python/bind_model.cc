// wavefit.Model: a URDF with its marker set, and its kinematics on arrays of configurations.

#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "core/fit/model_files.h"
#include "kinematics/forward_kinematics.h"
#include "tools/python/bindings.h"

namespace wavefit::python {
namespace {

// q as T x DOF rows from a (DOF,) or (T, DOF) array; `single` says which it was.
Eigen::MatrixXd ConfigurationRows(const kinematics::Model& model,
                                  const py::handle& q_in,
                                  bool* single) {
  Array q = Array::ensure(q_in);
  if (!q) ThrowValue("q must be an array of numbers");
  const int dofs = model.num_dofs();
  *single = q.ndim() == 1;
  if (!((q.ndim() == 1 && q.shape(0) == dofs) || (q.ndim() == 2 && q.shape(1) == dofs))) {
    std::ostringstream message;
    message << "q must have shape (" << dofs << ",) or (T, " << dofs << ") for the model's " << dofs
            << " DOFs, got (";
    for (py::ssize_t i = 0; i < q.ndim(); ++i) message << (i ? ", " : "") << q.shape(i);
    message << (q.ndim() == 1 ? ",)" : ")");
    ThrowValue(message.str());
  }
  const py::ssize_t rows = *single ? 1 : q.shape(0);
  Eigen::MatrixXd out(rows, dofs);
  const double* values = q.data();
  for (py::ssize_t r = 0; r < rows; ++r) {
    for (int c = 0; c < dofs; ++c) out(r, c) = values[r * dofs + c];
  }
  if (!out.allFinite()) ThrowValue("q must be finite (no NaN or infinity)");
  return out;
}

std::shared_ptr<PyModel> FromUrdf(const py::object& urdf,
                                  const py::object& markerset,
                                  const py::object& link_scales,
                                  double scale) {
  core::ModelFiles files;
  files.urdf = py::str(urdf).cast<std::string>();
  files.scale = scale;
  if (!markerset.is_none()) files.markerset = py::str(markerset).cast<std::string>();
  if (!link_scales.is_none()) files.link_scales = py::str(link_scales).cast<std::string>();
  if (!std::isfinite(scale) || scale <= 0) ThrowValue("scale must be positive");
  auto model = std::make_shared<kinematics::Model>();
  std::vector<std::string> warnings;
  std::string error;
  auto out = std::make_shared<PyModel>();
  if (!core::LoadModel(files, model.get(), &warnings, &error, nullptr, &out->marker_stiffness)) ThrowValue(error);
  out->model = model;
  out->urdf = files.urdf;
  out->markerset = files.markerset;
  out->link_scales = files.link_scales;
  out->scale = scale;
  return out;
}

// (DOF, 2) lower and upper position limits, rad or m; +-inf where the URDF gives none (the six
// base DOFs, continuous joints).
py::array_t<double> JointLimits(const PyModel& m) {
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd limits(m.model->num_dofs(), 2);
  for (int dof = 0; dof < m.model->num_dofs(); ++dof) {
    const kinematics::JointLimits& l = m.model->dof_limits(dof);
    limits(dof, 0) = l.has_position ? l.lower : -inf;
    limits(dof, 1) = l.has_position ? l.upper : inf;
  }
  return MatrixToArray(limits);
}

py::array_t<double> MarkerPositions(const PyModel& m, const py::handle& q_in) {
  bool single = false;
  const Eigen::MatrixXd q = ConfigurationRows(*m.model, q_in, &single);
  const py::ssize_t frames = q.rows(), markers = m.model->num_markers();
  py::array_t<double> out({frames, markers, static_cast<py::ssize_t>(3)});
  double* p = out.mutable_data();
  std::vector<Eigen::Vector3d> p_WM;
  for (py::ssize_t k = 0; k < frames; ++k) {
    kinematics::MarkerPositions(*m.model, q.row(k).transpose(), &p_WM);
    for (py::ssize_t j = 0; j < markers; ++j) {
      for (int c = 0; c < 3; ++c) p[(k * markers + j) * 3 + c] = p_WM[j][c];
    }
  }
  if (single) return py::array_t<double>(out[py::int_(0)]);
  return out;
}

py::array_t<double> BodyPoses(const PyModel& m, const py::handle& q_in) {
  bool single = false;
  const Eigen::MatrixXd q = ConfigurationRows(*m.model, q_in, &single);
  const py::ssize_t frames = q.rows(), bodies = m.model->num_bodies();
  py::array_t<double> out(
      {frames, bodies, static_cast<py::ssize_t>(4), static_cast<py::ssize_t>(4)});
  double* p = out.mutable_data();
  kinematics::ModelData data(*m.model);
  for (py::ssize_t k = 0; k < frames; ++k) {
    kinematics::ForwardKinematics(*m.model, q.row(k).transpose(), &data);
    for (py::ssize_t b = 0; b < bodies; ++b) {
      const Eigen::Matrix4d X = data.X_WB[b].matrix();
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) p[((k * bodies + b) * 4 + r) * 4 + c] = X(r, c);
      }
    }
  }
  if (single) return py::array_t<double>(out[py::int_(0)]);
  return out;
}

}  // namespace

void BindModel(py::module_& m) {
  py::class_<PyModel, std::shared_ptr<PyModel>>(m, "Model")
      .def_static(
          "from_urdf",
          &FromUrdf,
          py::arg("urdf"),
          py::arg("markerset") = py::none(),
          py::arg("link_scales") = py::none(),
          py::arg("scale") = 1.0,
          "The model of a URDF, scaled uniformly by `scale` and per link by the CSV `link_scales`\n"
          "(link,scale), with the markers of the CSV `markerset` (marker,link,x,y,z[,weight]).\n"
          "Raises ValueError naming the file and line for a bad file.")
      .def_property_readonly("dof_names", [](const PyModel& m) { return m.model->dof_names(); })
      .def_property_readonly("num_dofs", [](const PyModel& m) { return m.model->num_dofs(); })
      .def_property_readonly("marker_names",
                             [](const PyModel& m) {
                               std::vector<std::string> names;
                               for (const auto& marker : m.model->markers())
                                 names.push_back(marker.name);
                               return names;
                             })
      .def_property_readonly("body_names",
                             [](const PyModel& m) {
                               std::vector<std::string> names;
                               for (const auto& body : m.model->bodies())
                                 names.push_back(body.name);
                               return names;
                             })
      .def_property_readonly("joint_limits", &JointLimits)
      .def_property_readonly("urdf", [](const PyModel& m) { return m.urdf; })
      .def_property_readonly("markerset", [](const PyModel& m) { return m.markerset; })
      .def("marker_positions",
           &MarkerPositions,
           py::arg("q"),
           "World positions (T, M, 3) of the model's markers, m, at configurations q (T, DOF);\n"
           "(M, 3) for one q (DOF,).")
      .def("body_poses",
           &BodyPoses,
           py::arg("q"),
           "World poses X_WB (T, B, 4, 4) of the bodies (body_names; merged fixed links belong to\n"
           "their body) at configurations q (T, DOF); (B, 4, 4) for one q (DOF,).");
}

}  // namespace wavefit::python
