#pragma once

// What the files of the wavefit Python extension (_wavefit) share: the Python-side objects, the
// array and error helpers and the Bind* functions that PYBIND11_MODULE (module.cc) calls, one per
// subject (bind_model.cc, bind_markers.cc, bind_trajectory.cc, bind_fit.cc, bind_fit_result.cc).
//
// Errors: the library returns one-line messages; they become ValueError (bad input: files,
// arrays, options) or RuntimeError (a file that cannot be written). Nothing that can abort (glog
// CHECKs on sizes) is reached with unchecked input: shapes, sizes and finiteness are checked here
// first.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/fit/trajectory.h"
#include "core/io/marker_data.h"
#include "core/pipeline/fit_pipeline.h"
#include "core/pipeline/fit_request.h"
#include "kinematics/model.h"

namespace wavefit::python {

namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// The source the library's messages give markers made from arrays ("<arrays>: ...").
inline constexpr const char* kArraysSource = "<arrays>";

/// A model with the files it was read from (a fit's report names them) and the marker set's
/// stiffness column by marker name (a calibration setting, which a fit's request is given).
struct PyModel {
  std::shared_ptr<const kinematics::Model> model;
  std::string urdf, markerset, link_scales;
  double scale = 1;
  std::map<std::string, double> marker_stiffness;
};

/// A capture; `start` and `end` are the window read_markers kept (the fit's report gives them).
struct PyMarkers {
  std::shared_ptr<const io::MarkerData> data;
  double start = 0, end = -1;
};

struct PyTrajectory {
  std::shared_ptr<const core::Trajectory> trajectory;
};

/// A fit: the request it ran and what the pipeline made of it.
struct PyFitResult {
  core::FitRequest request;
  core::FitPipelineResult fit;
  /// The pipeline's notes, in order: ("progress" | "remark" | "warning" | "summary", line).
  std::vector<std::pair<std::string, std::string>> notes;
  /// WritePipelineOutputs updates `fit.errors`: one writer at a time.
  std::mutex writing;
};

[[noreturn]] void ThrowValue(const std::string& message);
/// RuntimeError(error) unless `ok` (a file that could not be written).
void Check(bool ok, const std::string& error);
std::string Repr(const py::handle& value);

py::array_t<double> MatrixToArray(const Eigen::MatrixXd& m);
py::array_t<double> VectorToArray(const std::vector<double>& values);
/// A number or 1-D array of finite seconds.
std::vector<double> FiniteTimes(const py::handle& times);
/// One round of a fit as the dict `progress` and FitResult.rounds give (window: its index).
py::dict RoundDict(const core::RoundSummary& round, int window);

void BindModel(py::module_& m);
void BindMarkers(py::module_& m);
void BindTrajectory(py::module_& m);
void BindFitResult(py::module_& m);
void BindFit(py::module_& m);

}  // namespace wavefit::python
