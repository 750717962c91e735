// wavefit.Trajectory (a fit's q(t), or one read back from coefficients.json), load_trajectory and
// the quaternion conversion the exports use.

#include <pybind11/stl.h>

#include "core/export/unitree_export.h"
#include "core/fit/trajectory_json.h"
#include "tools/python/bindings.h"

namespace wavefit::python {
namespace {

std::string Kind(const PyTrajectory& t) {
  const core::Trajectory* p = t.trajectory.get();
  if (dynamic_cast<const core::BasisTrajectory*>(p)) return "basis";
  if (dynamic_cast<const core::SampledTrajectory*>(p)) return "sampled";
  return "blended";
}

std::shared_ptr<PyTrajectory> LoadTrajectory(const std::string& path) {
  auto out = std::make_shared<PyTrajectory>();
  std::string error;
  if (!core::ReadTrajectoryJson(path, &out->trajectory, &error)) ThrowValue(error);
  return out;
}

py::array_t<double> QuaternionXyzw(const py::handle& r_in) {
  Array r = Array::ensure(r_in);
  if (!r || r.ndim() != 2 || r.shape(1) != 3) ThrowValue("rotation vectors must have shape (T, 3)");
  py::array_t<double> out({r.shape(0), static_cast<py::ssize_t>(4)});
  for (py::ssize_t k = 0; k < r.shape(0); ++k) {
    const Eigen::Vector3d v(r.at(k, 0), r.at(k, 1), r.at(k, 2));
    if (!v.allFinite()) ThrowValue("rotation vectors must be finite");
    const Eigen::Vector4d q = core::QuaternionXyzwFromRotationVector(v);
    for (int c = 0; c < 4; ++c) out.mutable_at(k, c) = q[c];
  }
  return out;
}

}  // namespace

void BindTrajectory(py::module_& m) {
  py::class_<PyTrajectory, std::shared_ptr<PyTrajectory>>(m, "Trajectory")
      .def(
          "sample",
          [](const PyTrajectory& t, const py::handle& times, int derivative) {
            if (derivative < 0 || derivative > 2) ThrowValue("derivative must be 0, 1 or 2");
            const std::vector<double> at = FiniteTimes(times);
            return MatrixToArray(t.trajectory->Evaluate(at, derivative));
          },
          py::arg("times"),
          py::arg("derivative") = 0,
          "q, q' or q'' (derivative 0, 1, 2) at each time (s): (T, DOF), rad and m per s^d.\n"
          "Times outside [start_time, end_time] are clamped.")
      .def_property_readonly("dof_names",
                             [](const PyTrajectory& t) { return t.trajectory->dof_names(); })
      .def_property_readonly("start_time",
                             [](const PyTrajectory& t) { return t.trajectory->start_time(); })
      .def_property_readonly("end_time",
                             [](const PyTrajectory& t) { return t.trajectory->end_time(); })
      .def_property_readonly("duration",
                             [](const PyTrajectory& t) { return t.trajectory->duration(); })
      .def_property_readonly("kind", &Kind)
      .def(
          "write_json",
          [](const PyTrajectory& t, const std::string& path) {
            std::string error;
            Check(core::WriteTrajectoryJson(*t.trajectory, path, &error), error);
          },
          py::arg("path"));
  m.def("load_trajectory", &LoadTrajectory, py::arg("path"));
  m.def("quaternion_xyzw", &QuaternionXyzw, py::arg("rotation_vectors"));
}

}  // namespace wavefit::python
