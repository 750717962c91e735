// wavefit.Markers and read_markers: captures from arrays or files, positions back as arrays.

#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "tools/python/bindings.h"

namespace wavefit::python {
namespace {

std::shared_ptr<PyMarkers> MarkersFromArrays(const py::handle& positions_in,
                                             const std::vector<std::string>& labels,
                                             double rate,
                                             double start_time) {
  Array positions = Array::ensure(positions_in);
  if (!positions) ThrowValue("positions must be an array of numbers");
  if (positions.ndim() != 3 || positions.shape(2) != 3) {
    std::ostringstream message;
    message << "positions must have shape (T, M, 3) (frames, markers, xyz in metres), got (";
    for (py::ssize_t i = 0; i < positions.ndim(); ++i)
      message << (i ? ", " : "") << positions.shape(i);
    message << (positions.ndim() == 1 ? ",)" : ")");
    ThrowValue(message.str());
  }
  const py::ssize_t frames = positions.shape(0), markers = positions.shape(1);
  if (static_cast<size_t>(markers) != labels.size()) {
    ThrowValue("labels must name each of the " + std::to_string(markers) +
               " markers of positions, got " + std::to_string(labels.size()) + " labels");
  }
  std::set<std::string> seen;
  for (const std::string& label : labels) {
    if (label.empty()) ThrowValue("labels must not be empty");
    if (!seen.insert(label).second) ThrowValue("label '" + label + "' is given twice");
  }
  if (frames < 2)
    ThrowValue("positions must have at least 2 frames, got " + std::to_string(frames));
  if (!std::isfinite(rate) || rate <= 0)
    ThrowValue("rate must be a positive number of frames per second");
  if (!std::isfinite(start_time) || start_time < 0)
    ThrowValue("start_time must be finite and >= 0 s");
  auto data = std::make_shared<io::MarkerData>();
  // The name the library's messages give the data ("<arrays>: no visible observation ...").
  data->source = kArraysSource;
  data->source_units = "m";
  data->rate = rate;
  data->start_time = start_time;
  data->names = labels;
  data->positions.resize(static_cast<size_t>(frames * markers));
  data->visible.resize(static_cast<size_t>(frames * markers));
  const double* p = positions.data();
  int visible = 0;
  for (py::ssize_t i = 0; i < frames * markers; ++i) {
    const Eigen::Vector3d y(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    if (y.hasNaN()) {
      data->positions[i] = Eigen::Vector3d::Zero();
      data->visible[i] = 0;
      continue;
    }
    if (!y.allFinite()) ThrowValue("positions must be finite or NaN (a gap), got an infinity");
    data->positions[i] = y;
    data->visible[i] = 1;
    ++visible;
  }
  if (visible == 0)
    ThrowValue("positions has no visible marker: no markers, or every value is NaN");
  return std::make_shared<PyMarkers>(PyMarkers{data});
}

py::array_t<double> MarkerPositionArray(const io::MarkerData& data) {
  const py::ssize_t frames = data.num_frames(), markers = data.num_markers();
  py::array_t<double> out({frames, markers, static_cast<py::ssize_t>(3)});
  double* p = out.mutable_data();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (py::ssize_t i = 0; i < frames * markers; ++i) {
    for (int c = 0; c < 3; ++c) p[3 * i + c] = data.visible[i] ? data.positions[i][c] : nan;
  }
  return out;
}

std::shared_ptr<PyMarkers> ReadMarkers(const std::string& path, double start, double end) {
  auto data = std::make_shared<io::MarkerData>();
  std::string error;
  if (!io::ReadMarkers(path, data.get(), &error)) ThrowValue(error);
  if (!io::SelectTimeWindow(start, end, data.get(), &error)) ThrowValue(error);
  return std::make_shared<PyMarkers>(PyMarkers{data, start, end});
}

}  // namespace

void BindMarkers(py::module_& m) {
  py::class_<PyMarkers, std::shared_ptr<PyMarkers>>(m, "Markers")
      .def(py::init(&MarkersFromArrays),
           py::arg("positions"),
           py::arg("labels"),
           py::arg("rate"),
           py::arg("start_time") = 0.0,
           "Markers from arrays: positions (T, M, 3) in metres, NaN where a marker is missing;\n"
           "labels, one per marker; rate in frames per second; start_time of frame 0, s.")
      .def_property_readonly("positions",
                             [](const PyMarkers& m) { return MarkerPositionArray(*m.data); })
      .def_property_readonly("labels", [](const PyMarkers& m) { return m.data->names; })
      .def_property_readonly("rate", [](const PyMarkers& m) { return m.data->rate; })
      .def_property_readonly("start_time", [](const PyMarkers& m) { return m.data->start_time; })
      .def_property_readonly("source", [](const PyMarkers& m) { return m.data->source; })
      .def_property_readonly("num_frames", [](const PyMarkers& m) { return m.data->num_frames(); })
      .def_property_readonly("times", [](const PyMarkers& m) {
        std::vector<double> times;
        for (int k = 0; k < m.data->num_frames(); ++k) times.push_back(m.data->time(k));
        return VectorToArray(times);
      });
  m.def(
      "read_markers", &ReadMarkers, py::arg("path"), py::arg("start") = 0.0, py::arg("end") = -1.0);
}

}  // namespace wavefit::python
