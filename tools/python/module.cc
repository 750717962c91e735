// The wavefit Python extension (_wavefit): the library's models, captures, fits and writers with
// numpy arrays in and out. The Python package tools/python/wavefit/ wraps it; users import that.
//
// Errors: the library returns one-line messages; they become ValueError (bad input: files,
// arrays, options) or RuntimeError (a file that cannot be written). Nothing that can abort (glog
// CHECKs on sizes) is reached with unchecked input: shapes, sizes and finiteness are checked here
// first. The GIL is released while a fit runs; the progress callback takes it back.

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <ceres/types.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/export/unitree_export.h"
#include "core/fit/fit.h"
#include "core/fit/fit_options.h"
#include "core/fit/model_files.h"
#include "core/fit/observations.h"
#include "core/fit/trajectory.h"
#include "core/fit/trajectory_json.h"
#include "core/fit/windowed_fit.h"
#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"
#include "core/pipeline/field_names.h"
#include "core/pipeline/fit_report.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/model.h"
#include "tools/cli/term_registry.h"

namespace py = pybind11;

namespace wavefit::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

constexpr const char* kArraysSource = "<arrays>";

[[noreturn]] void ThrowValue(const std::string& message) { throw py::value_error(message); }

struct PyModel {
  std::shared_ptr<const kinematics::Model> model;
  std::string urdf, markerset, link_scales;
  double scale = 1;
};

struct PyMarkers {
  std::shared_ptr<const io::MarkerData> data;
};

struct PyTrajectory {
  std::shared_ptr<const core::Trajectory> trajectory;
};

struct PyFitResult {
  std::shared_ptr<const kinematics::Model> model;
  std::string urdf, markerset, markers_source;
  core::Observations observations;
  core::FitOptions options;
  core::FitResult result;
  std::vector<core::WindowSummary> windows;
  std::vector<std::string> unmatched_labels, missing_markers;
};

// q as T x DOF rows from a (DOF,) or (T, DOF) array; `single` says which it was.
Eigen::MatrixXd ConfigurationRows(const kinematics::Model& model, const py::handle& q_in, bool* single) {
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

py::array_t<double> MatrixToArray(const Eigen::MatrixXd& m) {
  py::array_t<double> out({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto view = out.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < m.rows(); ++r) {
    for (py::ssize_t c = 0; c < m.cols(); ++c) view(r, c) = m(r, c);
  }
  return out;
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

// ---- options -------------------------------------------------------------------------------

std::string Upper(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::toupper(c); });
  return text;
}

std::string Repr(const py::handle& value) { return py::repr(value).cast<std::string>(); }

double AsDouble(const std::string& keyword, const py::handle& value) {
  if (py::isinstance<py::bool_>(value) || !(py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value) ||
                                            py::hasattr(value, "__float__"))) {
    ThrowValue(keyword + " must be a number, got " + Repr(value));
  }
  return value.cast<double>();
}

int AsInt(const std::string& keyword, const py::handle& value) {
  if (py::isinstance<py::bool_>(value) || !(py::isinstance<py::int_>(value) || py::hasattr(value, "__index__"))) {
    ThrowValue(keyword + " must be an integer, got " + Repr(value));
  }
  const long long v = py::int_(py::reinterpret_borrow<py::object>(value)).cast<long long>();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    ThrowValue(keyword + " is out of range, got " + std::to_string(v));
  }
  return static_cast<int>(v);
}

bool AsBool(const std::string& keyword, const py::handle& value) {
  const bool numpy_bool = py::type::of(value).attr("__name__").cast<std::string>() == "bool_";
  if (numpy_bool) return py::bool_(py::reinterpret_borrow<py::object>(value)).cast<bool>();
  if (!py::isinstance<py::bool_>(value)) ThrowValue(keyword + " must be True or False, got " + Repr(value));
  return value.cast<bool>();
}

std::string AsString(const std::string& keyword, const py::handle& value) {
  if (!py::isinstance<py::str>(value)) ThrowValue(keyword + " must be a string, got " + Repr(value));
  return value.cast<std::string>();
}

// What one keyword sets. `field` is the FitOptions path the library names in its errors
// ("basis.coarse_level must be 0..12"), so those messages can name the keyword instead.
struct OptionSetter {
  const char* keyword;
  const char* field;
  std::function<void(const std::string&, const py::handle&, core::FitOptions*, core::WindowOptions*)> set;
};

// The trust region, iteration limit and tolerances go to the batch solve and to the per-frame IK
// alike, as `wavefit fit` does with its flags; the linear solver is the batch solve's only.
template <typename Apply>
void BothSolvers(core::FitOptions* options, Apply apply) {
  apply(&options->solver.ceres);
  apply(&options->frame_ik.solver);
}

const std::vector<OptionSetter>& OptionSetters() {
  using FO = core::FitOptions;
  using WO = core::WindowOptions;
  using H = const py::handle&;
  using S = const std::string&;
  static const std::vector<OptionSetter> setters = {
      {"initial_guess", "initial_guess",
       [](S k, H v, FO* o, WO*) {
         if (!core::ParseInitialGuess(AsString(k, v), &o->initial_guess))
           ThrowValue(k + " must be 'sequential' or 'rigid', got " + Repr(v));
       }},
      {"degree", "basis.degree", [](S k, H v, FO* o, WO*) { o->basis.degree = AsInt(k, v); }},
      {"coarse_level", "basis.coarse_level", [](S k, H v, FO* o, WO*) { o->basis.coarse_level = AsInt(k, v); }},
      {"max_level", "basis.max_level", [](S k, H v, FO* o, WO*) { o->basis.max_level = AsInt(k, v); }},
      {"bspline_level", "basis.bspline_level", [](S k, H v, FO* o, WO*) { o->basis.bspline_level = AsInt(k, v); }},
      {"lift_complete_levels", "basis.lift_complete_levels",
       [](S k, H v, FO* o, WO*) { o->basis.lift_complete_levels = AsBool(k, v); }},
      {"lambda_", "prior.lambda", [](S k, H v, FO* o, WO*) { o->prior.lambda = AsDouble(k, v); }},
      {"order", "prior.order", [](S k, H v, FO* o, WO*) { o->prior.order = AsInt(k, v); }},
      {"velocity_lambda", "prior.velocity_lambda",
       [](S k, H v, FO* o, WO*) { o->prior.velocity_lambda = AsDouble(k, v); }},
      {"coefficient_threshold", "refinement.coefficient_threshold",
       [](S k, H v, FO* o, WO*) { o->refinement.coefficient_threshold = AsDouble(k, v); }},
      {"tolerance_m", "refinement.tolerance_m",
       [](S k, H v, FO* o, WO*) { o->refinement.tolerance_m = AsDouble(k, v); }},
      {"min_improvement", "refinement.min_improvement",
       [](S k, H v, FO* o, WO*) { o->refinement.min_improvement = AsDouble(k, v); }},
      {"max_rounds", "refinement.max_rounds", [](S k, H v, FO* o, WO*) { o->refinement.max_rounds = AsInt(k, v); }},
      {"round_iterations", "refinement.round_iterations",
       [](S k, H v, FO* o, WO*) { o->refinement.round_iterations = AsInt(k, v); }},
      {"refine_initial_guess", "refinement.refine_initial_guess",
       [](S k, H v, FO* o, WO*) { o->refinement.refine_initial_guess = AsBool(k, v); }},
      {"restarts", "frame_ik.restarts", [](S k, H v, FO* o, WO*) { o->frame_ik.restarts = AsInt(k, v); }},
      {"seed", "frame_ik.seed",
       [](S k, H v, FO* o, WO*) {
         const int seed = AsInt(k, v);
         if (seed < 0) ThrowValue(k + " must be >= 0, got " + std::to_string(seed));
         o->frame_ik.seed = static_cast<uint32_t>(seed);
       }},
      {"frame_ik_loss", "frame_ik.loss.type",
       [](S k, H v, FO* o, WO*) {
         if (!core::ParseLossType(AsString(k, v), &o->frame_ik.loss.type))
           ThrowValue(k + " must be 'none', 'huber' or 'cauchy', got " + Repr(v));
       }},
      {"frame_ik_loss_scale_m", "frame_ik.loss.scale_m",
       [](S k, H v, FO* o, WO*) { o->frame_ik.loss.scale_m = AsDouble(k, v); }},
      {"marker_loss", "marker_loss.type",
       [](S k, H v, FO* o, WO*) {
         if (!core::ParseLossType(AsString(k, v), &o->marker_loss.type))
           ThrowValue(k + " must be 'none', 'huber' or 'cauchy', got " + Repr(v));
       }},
      {"marker_loss_scale_m", "marker_loss.scale_m",
       [](S k, H v, FO* o, WO*) { o->marker_loss.scale_m = AsDouble(k, v); }},
      {"num_threads", "solver.num_threads", [](S k, H v, FO* o, WO*) { o->solver.num_threads = AsInt(k, v); }},
      {"block_layout", "solver.block_layout",
       [](S k, H v, FO* o, WO*) {
         if (!core::ParseBlockLayout(AsString(k, v), &o->solver.block_layout))
           ThrowValue(k + " must be 'chain', 'function' or 'dof', got " + Repr(v));
       }},
      {"compress_frames", "solver.compress_frames",
       [](S k, H v, FO* o, WO*) { o->solver.compress_frames = AsBool(k, v); }},
      {"trust_region_strategy_type", "solver.ceres.trust_region_strategy_type",
       [](S k, H v, FO* o, WO*) {
         ceres::TrustRegionStrategyType type;
         if (!ceres::StringToTrustRegionStrategyType(Upper(AsString(k, v)), &type))
           ThrowValue(k + " must be 'levenberg_marquardt' or 'dogleg', got " + Repr(v));
         BothSolvers(o, [&](ceres::Solver::Options* s) { s->trust_region_strategy_type = type; });
       }},
      {"dogleg_type", "solver.ceres.dogleg_type",
       [](S k, H v, FO* o, WO*) {
         std::string text = Upper(AsString(k, v));
         if (text.find("_DOGLEG") == std::string::npos) text += "_DOGLEG";
         ceres::DoglegType type;
         if (!ceres::StringToDoglegType(text, &type))
           ThrowValue(k + " must be 'traditional' or 'subspace', got " + Repr(v));
         BothSolvers(o, [&](ceres::Solver::Options* s) { s->dogleg_type = type; });
       }},
      {"linear_solver_type", "solver.ceres.linear_solver_type",
       [](S k, H v, FO* o, WO*) {
         const std::string text = Upper(AsString(k, v));
         if (text == "DENSE_SCHUR" || !ceres::StringToLinearSolverType(text, &o->solver.ceres.linear_solver_type))
           ThrowValue(k + " must be 'sparse_normal_cholesky', 'dense_qr', 'dense_normal_cholesky', 'cgnr', "
                          "'iterative_schur' or 'sparse_schur', got " + Repr(v));
       }},
      {"sparse_linear_algebra_library_type", "solver.ceres.sparse_linear_algebra_library_type",
       [](S k, H v, FO* o, WO*) {
         const std::string text = Upper(AsString(k, v));
         if (text == "NO_SPARSE" ||
             !ceres::StringToSparseLinearAlgebraLibraryType(text, &o->solver.ceres.sparse_linear_algebra_library_type))
           ThrowValue(k + " must be 'suite_sparse', 'eigen_sparse' or 'cx_sparse', got " + Repr(v));
       }},
      {"max_num_iterations", "solver.ceres.max_num_iterations",
       [](S k, H v, FO* o, WO*) {
         const int n = AsInt(k, v);
         if (n < 1) ThrowValue(k + " must be >= 1, got " + std::to_string(n));
         BothSolvers(o, [&](ceres::Solver::Options* s) { s->max_num_iterations = n; });
       }},
      {"function_tolerance", "solver.ceres.function_tolerance",
       [](S k, H v, FO* o, WO*) {
         const double x = AsDouble(k, v);
         BothSolvers(o, [&](ceres::Solver::Options* s) { s->function_tolerance = x; });
       }},
      {"gradient_tolerance", "solver.ceres.gradient_tolerance",
       [](S k, H v, FO* o, WO*) {
         const double x = AsDouble(k, v);
         BothSolvers(o, [&](ceres::Solver::Options* s) { s->gradient_tolerance = x; });
       }},
      {"parameter_tolerance", "solver.ceres.parameter_tolerance",
       [](S k, H v, FO* o, WO*) {
         const double x = AsDouble(k, v);
         BothSolvers(o, [&](ceres::Solver::Options* s) { s->parameter_tolerance = x; });
       }},
      {"compute_jacobian", "compute_jacobian", [](S k, H v, FO* o, WO*) { o->compute_jacobian = AsBool(k, v); }},
      {"window_seconds", "window_seconds", [](S k, H v, FO*, WO* w) { w->window_seconds = AsDouble(k, v); }},
      {"overlap_seconds", "overlap_seconds", [](S k, H v, FO*, WO* w) { w->overlap_seconds = AsDouble(k, v); }},
  };
  return setters;
}

// The library's field names in `message` ("basis.coarse_level", "ceres: ...") replaced by the
// keywords that set them, so the user reads the name they typed.
std::string InKeywordTerms(const std::string& message) {
  return wavefit::tools::RenameFields(message, [](const std::string& word) {
    for (const OptionSetter& setter : OptionSetters()) {
      if (word == setter.field) return std::string(setter.keyword);
    }
    return word;
  });
}

// A registered term's error names its command-line flag ("--limit_weight must be ..."); the
// Python keyword has the same name without the dashes.
std::string WithoutDashes(std::string message) {
  for (size_t at; (at = message.find("--")) != std::string::npos;) message.erase(at, 2);
  return message;
}

std::string TermValueText(const std::string& keyword, const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value) || py::hasattr(value, "__float__")) {
    std::ostringstream text;
    text.precision(17);
    text << value.cast<double>();
    return text.str();
  }
  ThrowValue(keyword + " must be a string or a number, got " + Repr(value));
}

struct ParsedOptions {
  core::FitOptions fit;
  core::WindowOptions window;
};

ParsedOptions ParseOptions(const std::string& method, const py::dict& keywords) {
  ParsedOptions parsed;
  if (!core::ParseMethod(method, &parsed.fit.method)) {
    ThrowValue("method must be 'wavelet', 'bspline' or 'sequential', got '" + method + "'");
  }
  tools::TermFlagValues term_values;
  std::set<std::string> term_flags;
  for (const auto& term : tools::RegisteredTerms()) {
    for (const auto& flag : term.flags) term_flags.insert(flag.name);
  }
  for (const auto& item : keywords) {
    std::string keyword = py::str(item.first).cast<std::string>();
    if (keyword == "lambda") keyword = "lambda_";
    if (term_flags.count(keyword)) {
      term_values[keyword] = TermValueText(keyword, item.second);
      continue;
    }
    const OptionSetter* found = nullptr;
    for (const OptionSetter& setter : OptionSetters()) {
      if (keyword == setter.keyword) found = &setter;
    }
    if (found == nullptr) {
      ThrowValue("unknown option '" + keyword + "' (see wavefit.option_names())");
    }
    found->set(keyword, item.second, &parsed.fit, &parsed.window);
  }
  std::string error;
  if (!tools::CreateTerms(term_values, &parsed.fit.terms, &error)) ThrowValue(WithoutDashes(error));
  if (!parsed.fit.IsValid(&error)) ThrowValue(InKeywordTerms(error));
  if (!parsed.window.IsValid(&error)) ThrowValue(InKeywordTerms(error));
  return parsed;
}

std::vector<std::string> OptionNames() {
  std::vector<std::string> names;
  for (const OptionSetter& setter : OptionSetters()) names.push_back(setter.keyword);
  for (const auto& term : tools::RegisteredTerms()) {
    for (const auto& flag : term.flags) names.push_back(flag.name);
  }
  return names;
}

// ---- fit -----------------------------------------------------------------------------------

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

// Thrown through the library from the progress callback when the callable raised: the fit
// unwinds between rounds (its state is all RAII) and the Python error is raised afterwards.
struct ProgressRaised {};

std::shared_ptr<PyFitResult> Fit(const PyMarkers& markers,
                                 const PyModel& model,
                                 const std::string& method,
                                 const py::object& progress,
                                 const py::dict& keywords) {
  if (!markers.data || !model.model) ThrowValue("markers and model must be wavefit objects");
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) {
    ThrowValue("progress must be callable or None, got " + Repr(progress));
  }
  ParsedOptions parsed = ParseOptions(method, keywords);
  auto out = std::make_shared<PyFitResult>();
  out->model = model.model;
  out->urdf = model.urdf;
  out->markerset = model.markerset;
  out->markers_source = markers.data->source == kArraysSource ? "" : markers.data->source;
  const io::MarkerData& data = *markers.data;
  std::vector<std::string> names;
  for (const kinematics::Marker& marker : model.model->markers()) names.push_back(marker.name);
  if (names.empty()) ThrowValue("the model has no markers: give Model.from_urdf a markerset");
  io::MarkerMatch match;
  std::string error;
  if (!io::MatchMarkers(data, names, {}, &match, &error)) ThrowValue(error);
  out->unmatched_labels = match.unmatched_labels;
  out->missing_markers = match.missing_markers;
  if (!core::MakeObservations(*model.model, data, match, &out->observations, &error)) ThrowValue(error);

  std::unique_ptr<py::error_already_set> raised;
  int window = 0;
  // Between rounds the fit also looks for a pending signal, so Ctrl-C stops it there.
  parsed.fit.on_round = [&](const core::RoundSummary& round) {
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress.is_none()) progress(RoundDict(round, window));
    } catch (py::error_already_set& e) {
      raised = std::make_unique<py::error_already_set>(std::move(e));
      throw ProgressRaised();
    }
  };
  parsed.window.on_window = [&](const core::WindowSummary&, int, double) { ++window; };
  out->options = parsed.fit;
  out->options.on_round = nullptr;
  bool ok = false;
  {
    py::gil_scoped_release release;
    try {
      ok = core::FitTrajectoryWindowed(*model.model, out->observations, parsed.fit, parsed.window, &out->result,
                                       &out->windows, &error);
    } catch (const ProgressRaised&) {
    }
  }
  if (raised) throw std::move(*raised);
  if (!ok) ThrowValue(InKeywordTerms(error));
  return out;
}

// ---- markers -------------------------------------------------------------------------------

std::shared_ptr<PyMarkers> MarkersFromArrays(const py::handle& positions_in,
                                             const std::vector<std::string>& labels,
                                             double rate,
                                             double start_time) {
  Array positions = Array::ensure(positions_in);
  if (!positions) ThrowValue("positions must be an array of numbers");
  if (positions.ndim() != 3 || positions.shape(2) != 3) {
    std::ostringstream message;
    message << "positions must have shape (T, M, 3) (frames, markers, xyz in metres), got (";
    for (py::ssize_t i = 0; i < positions.ndim(); ++i) message << (i ? ", " : "") << positions.shape(i);
    message << (positions.ndim() == 1 ? ",)" : ")");
    ThrowValue(message.str());
  }
  const py::ssize_t frames = positions.shape(0), markers = positions.shape(1);
  if (static_cast<size_t>(markers) != labels.size()) {
    ThrowValue("labels must name each of the " + std::to_string(markers) + " markers of positions, got " +
               std::to_string(labels.size()) + " labels");
  }
  std::set<std::string> seen;
  for (const std::string& label : labels) {
    if (label.empty()) ThrowValue("labels must not be empty");
    if (!seen.insert(label).second) ThrowValue("label '" + label + "' is given twice");
  }
  if (frames < 2) ThrowValue("positions must have at least 2 frames, got " + std::to_string(frames));
  if (!std::isfinite(rate) || rate <= 0) ThrowValue("rate must be a positive number of frames per second");
  if (!std::isfinite(start_time) || start_time < 0) ThrowValue("start_time must be finite and >= 0 s");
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
  if (visible == 0) ThrowValue("positions has no visible marker: no markers, or every value is NaN");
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

// ---- writers -------------------------------------------------------------------------------

std::vector<double> OutputGrid(const PyFitResult& r, double rate) {
  if (!std::isfinite(rate) || rate < 0 || rate > 1e5) ThrowValue("rate must be between 0 and 100000 Hz");
  return core::OutputTimes(r.observations, rate);
}

void Check(bool ok, const std::string& error) {
  if (!ok) throw std::runtime_error(error);
}

}  // namespace
}  // namespace wavefit::python

PYBIND11_MODULE(_wavefit, m) {
  using namespace wavefit;
  using namespace wavefit::python;
  m.doc() = "wavefit: smooth joint trajectories for humanoid robots from marker data (C++ core).";

  py::class_<PyModel, std::shared_ptr<PyModel>>(m, "Model")
      .def_static(
          "from_urdf",
          [](const py::object& urdf, const py::object& markerset, const py::object& link_scales, double scale) {
            core::ModelFiles files;
            files.urdf = py::str(urdf).cast<std::string>();
            files.scale = scale;
            if (!markerset.is_none()) files.markerset = py::str(markerset).cast<std::string>();
            if (!link_scales.is_none()) files.link_scales = py::str(link_scales).cast<std::string>();
            if (!std::isfinite(scale) || scale <= 0) ThrowValue("scale must be positive");
            auto model = std::make_shared<kinematics::Model>();
            std::vector<std::string> warnings;
            std::string error;
            if (!core::LoadModel(files, model.get(), &warnings, &error)) ThrowValue(error);
            auto out = std::make_shared<PyModel>();
            out->model = model;
            out->urdf = files.urdf;
            out->markerset = files.markerset;
            out->link_scales = files.link_scales;
            out->scale = scale;
            return out;
          },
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
                               for (const auto& marker : m.model->markers()) names.push_back(marker.name);
                               return names;
                             })
      .def_property_readonly("body_names",
                             [](const PyModel& m) {
                               std::vector<std::string> names;
                               for (const auto& body : m.model->bodies()) names.push_back(body.name);
                               return names;
                             })
      .def_property_readonly("joint_limits",
                             [](const PyModel& m) {
                               // (DOF, 2) lower and upper position limits, rad or m; +-inf where
                               // the URDF gives none (the six base DOFs, continuous joints).
                               const double inf = std::numeric_limits<double>::infinity();
                               Eigen::MatrixXd limits(m.model->num_dofs(), 2);
                               for (int dof = 0; dof < m.model->num_dofs(); ++dof) {
                                 const kinematics::JointLimits& l = m.model->dof_limits(dof);
                                 limits(dof, 0) = l.has_position ? l.lower : -inf;
                                 limits(dof, 1) = l.has_position ? l.upper : inf;
                               }
                               return MatrixToArray(limits);
                             })
      .def_property_readonly("urdf", [](const PyModel& m) { return m.urdf; })
      .def_property_readonly("markerset", [](const PyModel& m) { return m.markerset; })
      .def("marker_positions",
           [](const PyModel& m, const py::handle& q_in) {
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
           },
           py::arg("q"),
           "World positions (T, M, 3) of the model's markers, m, at configurations q (T, DOF);\n"
           "(M, 3) for one q (DOF,).")
      .def("body_poses",
           [](const PyModel& m, const py::handle& q_in) {
             bool single = false;
             const Eigen::MatrixXd q = ConfigurationRows(*m.model, q_in, &single);
             const py::ssize_t frames = q.rows(), bodies = m.model->num_bodies();
             py::array_t<double> out({frames, bodies, static_cast<py::ssize_t>(4), static_cast<py::ssize_t>(4)});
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
           },
           py::arg("q"),
           "World poses X_WB (T, B, 4, 4) of the bodies (body_names; merged fixed links belong to\n"
           "their body) at configurations q (T, DOF); (B, 4, 4) for one q (DOF,).");

  py::class_<PyMarkers, std::shared_ptr<PyMarkers>>(m, "Markers")
      .def(py::init(&MarkersFromArrays),
           py::arg("positions"),
           py::arg("labels"),
           py::arg("rate"),
           py::arg("start_time") = 0.0,
           "Markers from arrays: positions (T, M, 3) in metres, NaN where a marker is missing;\n"
           "labels, one per marker; rate in frames per second; start_time of frame 0, s.")
      .def_property_readonly("positions", [](const PyMarkers& m) { return MarkerPositionArray(*m.data); })
      .def_property_readonly("labels", [](const PyMarkers& m) { return m.data->names; })
      .def_property_readonly("rate", [](const PyMarkers& m) { return m.data->rate; })
      .def_property_readonly("start_time", [](const PyMarkers& m) { return m.data->start_time; })
      .def_property_readonly("source", [](const PyMarkers& m) { return m.data->source; })
      .def_property_readonly("num_frames", [](const PyMarkers& m) { return m.data->num_frames(); })
      .def_property_readonly("times", [](const PyMarkers& m) {
        std::vector<double> times;
        for (int k = 0; k < m.data->num_frames(); ++k) times.push_back(m.data->time(k));
        return py::array_t<double>(times.size(), times.data());
      });

  m.def(
      "read_markers",
      [](const std::string& path, double start, double end) {
        auto data = std::make_shared<io::MarkerData>();
        std::string error;
        if (!io::ReadMarkers(path, data.get(), &error)) ThrowValue(error);
        if (!io::SelectTimeWindow(start, end, data.get(), &error)) ThrowValue(error);
        return std::make_shared<PyMarkers>(PyMarkers{data});
      },
      py::arg("path"),
      py::arg("start") = 0.0,
      py::arg("end") = -1.0);

  py::class_<PyTrajectory, std::shared_ptr<PyTrajectory>>(m, "Trajectory")
      .def("sample",
           [](const PyTrajectory& t, const py::handle& times, int derivative) {
             if (derivative < 0 || derivative > 2) ThrowValue("derivative must be 0, 1 or 2");
             const std::vector<double> at = FiniteTimes(times);
             return MatrixToArray(t.trajectory->Evaluate(at, derivative));
           },
           py::arg("times"),
           py::arg("derivative") = 0,
           "q, q' or q'' (derivative 0, 1, 2) at each time (s): (T, DOF), rad and m per s^d.\n"
           "Times outside [start_time, end_time] are clamped.")
      .def_property_readonly("dof_names", [](const PyTrajectory& t) { return t.trajectory->dof_names(); })
      .def_property_readonly("start_time", [](const PyTrajectory& t) { return t.trajectory->start_time(); })
      .def_property_readonly("end_time", [](const PyTrajectory& t) { return t.trajectory->end_time(); })
      .def_property_readonly("duration", [](const PyTrajectory& t) { return t.trajectory->duration(); })
      .def_property_readonly("kind",
                             [](const PyTrajectory& t) -> std::string {
                               const core::Trajectory* p = t.trajectory.get();
                               if (dynamic_cast<const core::BasisTrajectory*>(p)) return "basis";
                               if (dynamic_cast<const core::SampledTrajectory*>(p)) return "sampled";
                               return "blended";
                             })
      .def("write_json",
           [](const PyTrajectory& t, const std::string& path) {
             std::string error;
             Check(core::WriteTrajectoryJson(*t.trajectory, path, &error), error);
           },
           py::arg("path"));

  m.def(
      "load_trajectory",
      [](const std::string& path) {
        auto out = std::make_shared<PyTrajectory>();
        std::string error;
        if (!core::ReadTrajectoryJson(path, &out->trajectory, &error)) ThrowValue(error);
        return out;
      },
      py::arg("path"));

  py::class_<PyFitResult, std::shared_ptr<PyFitResult>>(m, "FitResult")
      .def_property_readonly("trajectory",
                             [](const PyFitResult& r) {
                               return std::make_shared<PyTrajectory>(PyTrajectory{r.result.trajectory});
                             })
      .def_property_readonly("coefficients",
                             [](const PyFitResult& r) -> py::object {
                               auto one = [](const core::Trajectory* t) -> py::object {
                                 if (auto* b = dynamic_cast<const core::BasisTrajectory*>(t)) {
                                   return MatrixToArray(b->coefficients());
                                 }
                                 if (auto* s = dynamic_cast<const core::SampledTrajectory*>(t)) {
                                   return MatrixToArray(s->samples());
                                 }
                                 return py::none();
                               };
                               const core::Trajectory* t = r.result.trajectory.get();
                               if (auto* blended = dynamic_cast<const core::BlendedTrajectory*>(t)) {
                                 py::list windows;
                                 for (const auto& w : blended->windows()) windows.append(one(w.get()));
                                 return windows;
                               }
                               return one(t);
                             })
      .def_property_readonly("rounds",
                             [](const PyFitResult& r) {
                               py::list rounds;
                               int window = 0, previous = -1;
                               for (const auto& round : r.result.rounds) {
                                 if (round.round <= previous) ++window;
                                 previous = round.round;
                                 rounds.append(RoundDict(round, window));
                               }
                               return rounds;
                             })
      .def_property_readonly("windows",
                             [](const PyFitResult& r) {
                               py::list windows;
                               for (const core::WindowSummary& w : r.windows) {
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
                             })
      // With compute_jacobian=True: Ceres' Jacobian at the solution as coordinate triplets
      // (rows, cols, values) and its shape, for scipy.sparse.coo_matrix; None otherwise.
      .def_property_readonly("jacobian",
                             [](const PyFitResult& r) -> py::object {
                               const auto& J = r.result.jacobian;
                               if (J.rows() == 0) return py::none();
                               std::vector<int> rows, cols;
                               std::vector<double> values;
                               for (int row = 0; row < J.outerSize(); ++row) {
                                 for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(J, row); it;
                                      ++it) {
                                   rows.push_back(row);
                                   cols.push_back(static_cast<int>(it.col()));
                                   values.push_back(it.value());
                                 }
                               }
                               return py::make_tuple(py::array_t<int>(rows.size(), rows.data()),
                                                     py::array_t<int>(cols.size(), cols.data()),
                                                     py::array_t<double>(values.size(), values.data()),
                                                     py::make_tuple(J.rows(), J.cols()));
                             })
      .def_property_readonly("iterations", [](const PyFitResult& r) { return r.result.iterations; })
      .def_property_readonly("best_round", [](const PyFitResult& r) { return r.result.best_round; })
      .def_property_readonly("termination", [](const PyFitResult& r) { return r.result.termination; })
      .def_property_readonly("final_cost", [](const PyFitResult& r) { return r.result.final_cost; })
      .def_property_readonly("tolerance_m", [](const PyFitResult& r) { return r.result.tolerance_m; })
      .def_property_readonly("total_seconds", [](const PyFitResult& r) { return r.result.total_seconds; })
      .def_property_readonly("num_windows", [](const PyFitResult& r) { return std::max<size_t>(1, r.windows.size()); })
      .def_property_readonly("underdetermined_frames",
                             [](const PyFitResult& r) { return r.result.underdetermined_frames; })
      .def_property_readonly("term_parameters", [](const PyFitResult& r) { return r.result.term_parameters; })
      .def_property_readonly("unmatched_labels", [](const PyFitResult& r) { return r.unmatched_labels; })
      .def_property_readonly("missing_markers", [](const PyFitResult& r) { return r.missing_markers; })
      .def_property_readonly("frame_times",
                             [](const PyFitResult& r) {
                               return py::array_t<double>(r.observations.times.size(), r.observations.times.data());
                             })
      .def_property_readonly("dof_names", [](const PyFitResult& r) { return r.model->dof_names(); })
      .def_property_readonly("marker_rms_m",
                             [](const PyFitResult& r) {
                               return core::ComputeFitErrors(*r.model, r.observations, *r.result.trajectory).marker_rms_m;
                             })
      .def(
          "write_outputs",
          [](const PyFitResult& r, const std::string& directory, double rate, const std::string& limit_mapping,
             bool unitree_csv) {
            core::FitOutputOptions output;
            output.directory = directory;
            output.output_rate = rate;
            OutputGrid(r, rate);
            output.markers_path = r.markers_source;
            output.model_path = r.urdf;
            output.markerset_path = r.markerset;
            if (!core::ParseLimitMapping(limit_mapping, &output.limit_mapping)) {
              ThrowValue("limit_mapping must be 'none' or 'scale', got '" + limit_mapping + "'");
            }
            if (unitree_csv) output.exports.formats = {core::ExportFormat::kUnitreeCsv};
            std::string error;
            py::gil_scoped_release release;
            Check(core::WriteFitOutputs(*r.model, r.observations, r.options, r.result, r.windows, output, nullptr,
                                        &error),
                  error);
          },
          py::arg("directory"),
          py::arg("rate") = 0.0,
          py::arg("limit_mapping") = "none",
          py::arg("unitree_csv") = false)
      .def(
          "write_unitree_csv",
          [](const PyFitResult& r, const std::string& path, double rate) {
            const Eigen::MatrixXd q = r.result.trajectory->Evaluate(OutputGrid(r, rate), 0);
            std::string error;
            Check(core::WriteUnitreeCsv(path, *r.model, q, &error), error);
          },
          py::arg("path"),
          py::arg("rate") = 0.0)
      .def(
          "write_trajectory_csv",
          [](const PyFitResult& r, const std::string& path, double rate, int derivative) {
            if (derivative < 0 || derivative > 2) ThrowValue("derivative must be 0, 1 or 2");
            const std::vector<double> times = OutputGrid(r, rate);
            const Eigen::MatrixXd q = r.result.trajectory->Evaluate(times, derivative);
            std::string error;
            Check(core::WriteTrajectoryCsv(path, r.model->dof_names(), times, q, &error), error);
          },
          py::arg("path"),
          py::arg("rate") = 0.0,
          py::arg("derivative") = 0)
      .def(
          "write_coefficients_json",
          [](const PyFitResult& r, const std::string& path) {
            std::string error;
            Check(core::WriteTrajectoryJson(*r.result.trajectory, path, &error), error);
          },
          py::arg("path"))
      .def("output_times", [](const PyFitResult& r, double rate) {
        const std::vector<double> times = OutputGrid(r, rate);
        return py::array_t<double>(times.size(), times.data());
      }, py::arg("rate") = 0.0)
      .def_property_readonly("model", [](const PyFitResult& r) {
        auto out = std::make_shared<PyModel>();
        out->model = r.model;
        out->urdf = r.urdf;
        out->markerset = r.markerset;
        return out;
      });

  m.def("fit",
        &Fit,
        py::arg("markers"),
        py::arg("model"),
        py::arg("method") = "wavelet",
        py::arg("progress") = py::none(),
        py::arg("options") = py::dict());
  m.def("option_names", &OptionNames);
  m.def("registered_terms", []() {
    py::list terms;
    for (const auto& term : tools::RegisteredTerms()) {
      py::list flags;
      for (const auto& flag : term.flags) {
        flags.append(py::dict(py::arg("name") = flag.name, py::arg("default") = flag.default_value,
                              py::arg("help") = flag.help));
      }
      terms.append(py::dict(py::arg("name") = term.name, py::arg("summary") = term.summary,
                            py::arg("options") = flags));
    }
    return terms;
  });
  m.def("quaternion_xyzw", [](const py::handle& r_in) {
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
  });
}
