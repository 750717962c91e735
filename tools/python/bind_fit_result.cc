// wavefit's FitResult (the package wraps it): the fitted trajectory, the fit's rounds and windows,
// its analyses and the writers of its files.

#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>

#include "core/export/unitree_export.h"
#include "core/fit/trajectory_json.h"
#include "core/pipeline/fit_report.h"
#include "core/pipeline/robot_stage_outputs.h"
#include "tools/python/fit_result_dicts.h"

namespace wavefit::python {

py::dict RoundDict(const core::RoundSummary& round, int window) {
  py::dict d;
  d["round"] = round.round;
  d["window"] = window;
  d["functions_per_level"] = round.functions_per_level;
  d["functions"] = round.num_functions;
  d["added"] = round.added;
  d["removed"] = round.removed;
  d["cost"] = round.cost;
  d["marker_rms_m"] = round.marker_rms_m;
  d["iterations"] = round.iterations;
  d["termination"] = round.termination;
  d["seconds"] = round.seconds;
  return d;
}

namespace {

std::vector<double> OutputGrid(const PyFitResult& r, double rate) {
  if (!std::isfinite(rate) || rate < 0 || rate > 1e5)
    ThrowValue("rate must be between 0 and 100000 Hz");
  return core::OutputTimes(r.fit.observations, rate);
}

// The motion that executes: the robot stage's when it ran (a scaled model), else the fit's.
const core::FitResult& Executed(const PyFitResult& r) { return r.fit.robot_stage_ran ? r.fit.robot.fit : r.fit.fit; }
const kinematics::Model& ExecutedModel(const PyFitResult& r) {
  return r.fit.robot_stage_ran ? r.fit.robot.robot : r.fit.model;
}

py::object Coefficients(const PyFitResult& r) {
  auto one = [](const core::Trajectory* t) -> py::object {
    if (auto* b = dynamic_cast<const core::BasisTrajectory*>(t))
      return MatrixToArray(b->coefficients());
    if (auto* s = dynamic_cast<const core::SampledTrajectory*>(t))
      return MatrixToArray(s->samples());
    return py::none();
  };
  const core::Trajectory* t = Executed(r).trajectory.get();
  if (auto* blended = dynamic_cast<const core::BlendedTrajectory*>(t)) {
    py::list windows;
    for (const auto& w : blended->windows()) windows.append(one(w.get()));
    return windows;
  }
  return one(t);
}

py::list Rounds(const PyFitResult& r) {
  py::list rounds;
  int window = 0, previous = -1;
  for (const auto& round : r.fit.fit.rounds) {
    if (round.round <= previous) ++window;
    previous = round.round;
    rounds.append(RoundDict(round, window));
  }
  return rounds;
}

py::list Windows(const PyFitResult& r) {
  py::list windows;
  for (const core::WindowSummary& w : r.fit.windows) {
    py::dict d;
    d["window"] = w.index;
    d["first_frame"] = w.first_frame;
    d["last_frame"] = w.last_frame;
    d["start_time_s"] = w.start_time;
    d["end_time_s"] = w.end_time;
    d["rounds"] = w.rounds;
    d["iterations"] = w.iterations;
    d["functions"] = w.functions;
    d["marker_rms_m"] = w.marker_rms_m;
    d["seconds"] = w.seconds;
    windows.append(d);
  }
  return windows;
}

// Ceres' Jacobian at the solution as coordinate triplets (rows, cols, values) and its shape, for
// scipy.sparse.coo_matrix; None unless the fit computed it (dump_jacobian).
py::object Jacobian(const PyFitResult& r) {
  const auto& J = r.fit.fit.jacobian;
  if (J.rows() == 0) return py::none();
  std::vector<int> rows, cols;
  std::vector<double> values;
  for (int row = 0; row < J.outerSize(); ++row) {
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(J, row); it; ++it) {
      rows.push_back(row);
      cols.push_back(static_cast<int>(it.col()));
      values.push_back(it.value());
    }
  }
  return py::make_tuple(py::array_t<int>(rows.size(), rows.data()),
                        py::array_t<int>(cols.size(), cols.data()),
                        VectorToArray(values),
                        py::make_tuple(J.rows(), J.cols()));
}

// The files of `wavefit fit --out=DIR` for this fit, as the fit's request asked for them unless
// the arguments say otherwise (None: the request's).
void WriteOutputs(PyFitResult& r,
                  const std::string& directory,
                  const py::object& rate,
                  const py::object& limit_mapping,
                  const py::object& unitree_csv) {
  core::FitRequest request = r.request;
  if (!rate.is_none()) {
    request.rate = rate.cast<double>();
    OutputGrid(r, request.rate);
    if (request.uncertainty && request.rate != r.request.rate) {
      ThrowValue(
          "rate: the uncertainty is on the fit's output times; write the outputs at its rate (" +
          py::str("{:g}").format(r.request.rate).cast<std::string>() + " Hz) or fit with rate=...");
    }
  }
  if (!limit_mapping.is_none()) {
    const std::string name = py::str(limit_mapping).cast<std::string>();
    if (!core::ParseLimitMapping(name, &request.limit_mapping)) {
      ThrowValue("limit_mapping must be 'none' or 'scale', got '" + name + "'");
    }
  }
  if (!unitree_csv.is_none()) {
    request.exports.formats.clear();
    if (unitree_csv.cast<bool>()) request.exports.formats = {core::ExportFormat::kUnitreeCsv};
  }
  std::string error;
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(r.writing);
  if (r.fit.robot_stage_ran) {
    request.out = directory;
    Check(core::WriteRobotStageOutputs(request, &r.fit, &error), error);
  } else {
    Check(core::WritePipelineOutputs(request, directory, &r.fit, &error), error);
  }
}

void WriteUnitreeCsv(const PyFitResult& r, const std::string& path, double rate) {
  const Eigen::MatrixXd q = Executed(r).trajectory->Evaluate(OutputGrid(r, rate), 0);
  std::string error;
  Check(core::WriteUnitreeCsv(path, ExecutedModel(r), q, &error), error);
}

void WriteTrajectoryCsv(const PyFitResult& r,
                        const std::string& path,
                        double rate,
                        int derivative) {
  if (derivative < 0 || derivative > 2) ThrowValue("derivative must be 0, 1 or 2");
  const std::vector<double> times = OutputGrid(r, rate);
  const Eigen::MatrixXd q = Executed(r).trajectory->Evaluate(times, derivative);
  std::string error;
  Check(core::WriteTrajectoryCsv(path, ExecutedModel(r).dof_names(), times, q, &error), error);
}

// The fitted model (calibrated when the fit calibrated); it keeps the result alive.
std::shared_ptr<PyModel> FittedModel(const std::shared_ptr<PyFitResult>& r) {
  auto out = std::make_shared<PyModel>();
  out->model = std::shared_ptr<const kinematics::Model>(r, &r->fit.model);
  out->urdf = r->fit.model_path;
  out->markerset = r->fit.markerset_path;
  out->marker_stiffness = r->request.calibration.marker_stiffness;
  if (!r->request.calibrate) {
    out->link_scales = r->request.model_files.link_scales;
    out->scale = r->request.model_files.scale;
  }
  return out;
}

}  // namespace

void BindFitResult(py::module_& m) {
  using R = const PyFitResult&;
  py::class_<PyFitResult, std::shared_ptr<PyFitResult>>(m, "FitResult")
      .def_property_readonly(
          "trajectory",
          [](R r) { return std::make_shared<PyTrajectory>(PyTrajectory{Executed(r).trajectory}); })
      .def_property_readonly("first_stage_trajectory",
                             [](R r) -> py::object {
                               if (!r.fit.robot_stage_ran) return py::none();
                               return py::cast(std::make_shared<PyTrajectory>(PyTrajectory{r.fit.fit.trajectory}));
                             })
      .def_property_readonly("coefficients", &Coefficients)
      .def_property_readonly("rounds", &Rounds)
      .def_property_readonly("windows", &Windows)
      .def_property_readonly("jacobian", &Jacobian)
      .def_property_readonly("iterations", [](R r) { return r.fit.fit.iterations; })
      .def_property_readonly("best_round", [](R r) { return r.fit.fit.best_round; })
      .def_property_readonly("termination", [](R r) { return r.fit.fit.termination; })
      .def_property_readonly("final_cost", [](R r) { return r.fit.fit.final_cost; })
      .def_property_readonly("tolerance_m", [](R r) { return r.fit.fit.tolerance_m; })
      .def_property_readonly("total_seconds", [](R r) { return r.fit.fit.total_seconds; })
      .def_property_readonly("num_windows",
                             [](R r) { return std::max<size_t>(1, r.fit.windows.size()); })
      .def_property_readonly("underdetermined_frames",
                             [](R r) { return r.fit.fit.underdetermined_frames; })
      .def_property_readonly("term_parameters", [](R r) { return r.fit.fit.term_parameters; })
      .def_property_readonly("unmatched_labels", [](R r) { return r.fit.unmatched_labels; })
      .def_property_readonly("missing_markers", [](R r) { return r.fit.missing_markers; })
      .def_property_readonly("notes", [](R r) { return r.notes; })
      .def_property_readonly("lambda_", [](R r) { return r.fit.options.prior.lambda; })
      .def_property_readonly("lambda_selection", &LambdaSelectionDict)
      .def_property_readonly("self_check", &SelfCheckDict)
      .def_property_readonly("uncertainty", &UncertaintyDict)
      .def_property_readonly("data_quality", &DataQualityDict)
      .def_property_readonly("frame_times",
                             [](R r) { return VectorToArray(r.fit.observations.times); })
      .def_property_readonly("dof_names", [](R r) { return ExecutedModel(r).dof_names(); })
      .def_property_readonly("marker_rms_m",
                             [](R r) {
                               return core::ComputeFitErrors(
                                          r.fit.model, r.fit.observations, *r.fit.fit.trajectory)
                                   .marker_rms_m;
                             })
      .def("write_outputs",
           &WriteOutputs,
           py::arg("directory"),
           py::arg("rate") = py::none(),
           py::arg("limit_mapping") = py::none(),
           py::arg("unitree_csv") = py::none())
      .def("write_unitree_csv", &WriteUnitreeCsv, py::arg("path"), py::arg("rate") = 0.0)
      .def("write_trajectory_csv",
           &WriteTrajectoryCsv,
           py::arg("path"),
           py::arg("rate") = 0.0,
           py::arg("derivative") = 0)
      .def(
          "write_coefficients_json",
          [](R r, const std::string& path) {
            std::string error;
            Check(core::WriteTrajectoryJson(*Executed(r).trajectory, path, &error), error);
          },
          py::arg("path"))
      .def(
          "output_times",
          [](R r, double rate) { return VectorToArray(OutputGrid(r, rate)); },
          py::arg("rate") = 0.0)
      .def_property_readonly("model", &FittedModel);
}

}  // namespace wavefit::python
