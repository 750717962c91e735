#include "tools/python/bindings.h"

#include <cmath>
#include <stdexcept>

namespace wavefit::python {

void ThrowValue(const std::string& message) { throw py::value_error(message); }

void Check(bool ok, const std::string& error) {
  if (!ok) throw std::runtime_error(error);
}

std::string Repr(const py::handle& value) { return py::repr(value).cast<std::string>(); }

py::array_t<double> MatrixToArray(const Eigen::MatrixXd& m) {
  py::array_t<double> out({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto view = out.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < m.rows(); ++r) {
    for (py::ssize_t c = 0; c < m.cols(); ++c) view(r, c) = m(r, c);
  }
  return out;
}

py::array_t<double> VectorToArray(const std::vector<double>& values) {
  return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
}

std::vector<double> FiniteTimes(const py::handle& times_in) {
  Array times = Array::ensure(times_in);
  if (!times || times.ndim() > 1) ThrowValue("times must be a number or a 1-D array of seconds");
  std::vector<double> out(times.data(), times.data() + times.size());
  for (double t : out) {
    if (!std::isfinite(t)) ThrowValue("times must be finite (no NaN or infinity)");
  }
  return out;
}

}  // namespace wavefit::python
