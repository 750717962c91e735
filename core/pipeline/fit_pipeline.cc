#include "core/pipeline/fit_pipeline.h"

#include <cmath>
#include <map>

#include "core/fit/load_observations.h"
#include "core/io/marker_matching.h"
#include "core/io/printf_text.h"
#include "core/pipeline/fit_report.h"
#include "core/pipeline/option_table.h"
#include "core/pipeline/robot_stage_outputs.h"
#include "core/setup/calibration_steps.h"
#include "core/setup/scale_check.h"

namespace wavefit::core {
namespace {

// The steps share the request, what the user is told and where errors name options.
struct Context {
  const FitRequest& request;
  const FitPipelineEvents& events;
  const std::string& prefix;

  void Note(const std::string& line, NoteKind kind) const {
    if (events.on_note) events.on_note(line, kind);
  }
  CalibrationNote CalibrationNotes() const {
    return [this](const std::string& line, bool to_stdout) {
      if (!to_stdout) Note(line, NoteKind::kRemark);
      else if (events.on_summary) events.on_summary(line);
    };
  }
};

// The window and the label renaming of a capture read for `request`.
bool LoadOptions(const FitRequest& request, double start, double end, ObservationLoadOptions* options,
                 std::string* error) {
  options->start = start;
  options->end = end;
  return request.marker_map.empty() || io::ReadMarkerMap(request.marker_map, &options->file_to_model, error);
}

// The observations of capture `path` in [start, end], with the unmatched labels and the missing
// markers told as notes.
bool LoadCapture(const Context& c, const std::string& path, double start, double end,
                 const kinematics::Model& model, FitPipelineResult* result, Observations* observations,
                 std::string* error) {
  ObservationLoadOptions options;
  if (!LoadOptions(c.request, start, end, &options, error)) return false;
  if (!options.IsValid(error)) return *error = c.prefix + *error, false;
  ObservationLoadReport report;
  const bool loaded = LoadObservations(path, options, model, observations, &report, error);
  if (!report.unmatched_labels.empty()) {
    std::string list;
    for (const std::string& label : report.unmatched_labels) list += (list.empty() ? "" : ", ") + label;
    c.Note(io::PrintfText("%zu file markers not in the marker set (ignored): %s", report.unmatched_labels.size(),
                  list.c_str()),
           NoteKind::kRemark);
  }
  for (const std::string& missing : report.missing_markers) {
    c.Note("marker set marker " + missing + " is not in " + path, NoteKind::kWarning);
  }
  if (observations == &result->observations) {
    result->unmatched_labels = report.unmatched_labels;
    result->missing_markers = report.missing_markers;
  }
  return loaded;
}

// `*marker_stiffness` is the request's, with the marker set's stiffness column when the set is read
// here (a model in memory comes with the request's alone).
bool LoadModelAndCapture(const Context& c, const FitPipelineInputs& inputs, FitPipelineResult* result,
                         std::vector<std::string>* links_only, std::map<std::string, double>* marker_stiffness,
                         std::string* error) {
  const FitRequest& request = c.request;
  *marker_stiffness = request.calibration.marker_stiffness;
  if (inputs.model != nullptr) {
    result->model = *inputs.model;
  } else {
    if (request.model_files.urdf.empty()) return *error = c.prefix + "model=FILE.urdf is required", false;
    if (request.model_files.markerset.empty()) return *error = c.prefix + "markerset=FILE.csv is required", false;
    std::vector<std::string> warnings;
    const bool loaded = LoadModel(request.model_files, &result->model, &warnings, error,
                                  request.calibrate ? links_only : nullptr, marker_stiffness);
    for (const std::string& warning : warnings) c.Note(warning, NoteKind::kWarning);
    if (!loaded) return false;
  }
  if (inputs.markers == nullptr) {
    return LoadCapture(c, request.markers, request.start, request.end, result->model, result,
                       &result->observations, error);
  }
  std::vector<std::string> names;
  for (const kinematics::Marker& marker : result->model.markers()) names.push_back(marker.name);
  if (names.empty()) return *error = "the model has no markers: give it a marker set", false;
  io::MarkerMatch match;
  if (!io::MatchMarkers(*inputs.markers, names, {}, &match, error)) return false;
  result->unmatched_labels = match.unmatched_labels;
  result->missing_markers = match.missing_markers;
  return MakeObservations(result->model, *inputs.markers, match, &result->observations, error);
}

// A robot model used on a human capture without its scales fits at several times the marker error
// it could reach, with nothing else to tell the user why.
void WarnIfBadlyScaled(const Context& c, const FitPipelineResult& result) {
  const std::vector<SegmentScale> segments = CompareMarkerDistances(result.model, result.observations);
  if (!IsBadlyScaled(segments)) return;
  const std::vector<SegmentScale> bad = BadlyScaledSegments(segments);
  std::string worst;
  for (size_t i = 0; i < bad.size() && i < 4; ++i) {
    worst += io::PrintfText("%s%s x%.2f", i == 0 ? "" : ", ", bad[i].body.c_str(), bad[i].ratio);
  }
  c.Note(io::PrintfText("the capture's marker distances differ from the model's by more than 10 %% on %zu segment(s) "
                "(capture/model: %s): scale the model (%slink_scales=FILE, %sscale) or calibrate it (%scalibrate)",
                bad.size(), worst.c_str(), c.prefix.c_str(), c.prefix.c_str(), c.prefix.c_str()),
         NoteKind::kWarning);
}

// Trials in order, e.g. a static trial for the offsets and scales, then a range of motion for the
// joint centres; each calibration starts from the last one's model.
bool CalibrateModel(const Context& c, const std::vector<std::string>& links_only,
                    const std::map<std::string, double>& marker_stiffness, FitPipelineResult* result,
                    std::string* error) {
  const FitRequest& request = c.request;
  if (request.out.empty()) return *error = c.prefix + "calibrate needs " + c.prefix + "out", false;
  CalibrationOptions calibration = request.calibration;
  calibration.marker_stiffness = marker_stiffness;
  calibration.ik = request.fit.frame_ik;
  calibration.num_threads = request.fit.solver.num_threads;
  std::vector<std::string> sources = request.calibration_markers;
  std::vector<Observations> trials(sources.size());
  for (size_t t = 0; t < sources.size(); ++t) {
    if (!LoadCapture(c, sources[t], 0, -1, result->model, result, &trials[t], error)) return false;
  }
  if (sources.empty()) {
    sources.push_back(request.markers.empty() ? std::string("<arrays>") : request.markers);
    trials.push_back(result->observations);
  }
  // Offsets left empty are placed on the last trial (a moving one, by the order above), with the
  // first of several as the neutral standing pose when it stands.
  const bool neutral = trials.size() > 1;
  const CalibrationNote note = c.CalibrationNotes();
  if (!links_only.empty() &&
      !PlaceLinksOnlyMarkers(sources.back(), trials.back(), neutral ? sources.front() : "",
                             neutral ? trials.front() : Observations(), links_only, calibration.ik,
                             calibration.marker_stiffness, note,
                             &result->model, error)) {
    return false;
  }
  for (size_t t = 0; t < trials.size(); ++t) {
    if (!CalibrateAndWrite(sources[t], trials[t], calibration, request.out, note, &result->model, error)) {
      return false;
    }
  }
  result->model_path = request.out + "/model.urdf";
  result->markerset_path = request.out + "/markerset.csv";
  return true;
}

// The self-check and the uncertainty describe the fit written: at the chosen weight (the
// geometric mean of the windows' for a refit over windows).
double ChosenLambda(const AutoLambdaResult& selection) {
  if (selection.windows.size() == 1) return selection.windows.front().lambda;
  double log_sum = 0;
  for (const LambdaSelection& window : selection.windows) log_sum += std::log(window.lambda);
  return std::exp(log_sum / selection.windows.size());
}

bool FitAndChooseLambda(const Context& c, FitPipelineResult* result, std::string* error) {
  const FitRequest& request = c.request;
  result->options = request.fit;
  WindowOptions window = request.window;
  const bool windowed = result->options.method != Method::kSequential &&
                        PlanWindows(result->observations, window).size() > 1;
  // A long clip reports one line per window; a short one a line per round.
  window.on_window = c.events.on_window;
  if (!windowed) result->options.on_round = c.events.on_round;
  const std::string source = request.markers.empty() ? std::string("<arrays>") : request.markers;
  if (!FitTrajectoryWindowed(result->model, result->observations, result->options, window, &result->fit,
                             &result->windows, error)) {
    *error = source + ": " + InOptionNames(*error, c.prefix);
    return false;
  }
  result->options.on_round = nullptr;
  if (!request.auto_lambda) return true;
  if (!ApplyAutoLambda(result->model, result->observations, result->options, request.window, request.lambda,
                       &result->fit, &result->lambda_selection, error)) {
    *error = source + ": " + c.prefix + "lambda=auto: " + *error;
    return false;
  }
  for (const LambdaSelection& selected : result->lambda_selection.windows) {
    c.Note(io::PrintfText("lambda=auto: %.3g (%.2f-%.2f s), %.2f s", selected.lambda, selected.start_time,
                  selected.end_time, result->lambda_selection.seconds),
           NoteKind::kProgress);
  }
  result->options.prior.lambda = ChosenLambda(result->lambda_selection);
  return true;
}

bool Analyse(const Context& c, FitPipelineResult* result, std::string* error) {
  const FitRequest& request = c.request;
  const std::string source = request.markers.empty() ? std::string("<arrays>") : request.markers;
  if (request.self_check > 0) {
    SelfCheckOptions check;
    check.marker_spans = request.self_check;
    check.seed = request.fit.frame_ik.seed;
    if (!RunSelfCheck(result->model, result->observations, result->options, request.window, check,
                      &result->self_check, error)) {
      *error = source + ": " + *error;
      return false;
    }
    const SelfCheckResult& s = result->self_check;
    c.Note(io::PrintfText("self-check: %zu spans, %d hidden samples: fill error %.2f mm (%s), %.2f mm (per-frame IK), %.1f s",
                  s.spans.size(), s.samples, s.fit_rms_m * 1e3, MethodName(result->options.method).c_str(),
                  s.ik_rms_m * 1e3, s.seconds),
           NoteKind::kProgress);
  }
  if (request.uncertainty) {
    UncertaintyOptions options;
    options.threshold_rad = request.sigma_threshold_rad;
    if (!ComputeUncertainty(result->model, result->observations, result->options, request.window, result->fit,
                            OutputTimes(result->observations, request.rate), options, &result->uncertainty,
                            error)) {
      *error = source + ": " + c.prefix + "uncertainty: " + *error;
      return false;
    }
    c.Note(io::PrintfText("uncertainty: %zu spans above %.1f deg, %.2f s", result->uncertainty.above_threshold.size(),
                  request.sigma_threshold_rad * 180 / M_PI, result->uncertainty.seconds),
           NoteKind::kProgress);
  }
  result->data_quality = AnalyseDataQuality(result->model, result->observations,
                                            result->fit.trajectory->Evaluate(result->observations.times, 0));
  return true;
}

}  // namespace

bool WritePipelineOutputs(const FitRequest& request,
                          const std::string& directory,
                          FitPipelineResult* result,
                          std::string* error,
                          const std::function<void(nlohmann::json* report)>& edit_report) {
  FitOutputOptions output;
  output.edit_report = edit_report;
  if (request.auto_lambda) output.lambda_selection = &result->lambda_selection;
  if (request.self_check > 0) output.self_check = &result->self_check;
  if (request.uncertainty) output.uncertainty = &result->uncertainty;
  output.data_quality = &result->data_quality;
  output.directory = directory;
  output.output_rate = request.rate;
  output.markers_path = request.markers;
  output.model_path = result->model_path;
  output.markerset_path = result->markerset_path;
  output.limit_mapping = request.limit_mapping;
  output.exports = request.exports;
  output.options_hash = request.options_hash;
  output.option_values = OptionValues(request);
  return WriteFitOutputs(result->model, result->observations, result->options, result->fit, result->windows, output,
                         &result->errors, error);
}

bool RunFitPipeline(const FitRequest& request,
                    const FitPipelineInputs& inputs,
                    const FitPipelineEvents& events,
                    const std::string& option_prefix,
                    FitPipelineResult* result,
                    std::string* error) {
  const Context c{request, events, option_prefix};
  if (!request.IsValid(error, option_prefix)) return false;
  if (inputs.markers == nullptr && request.markers.empty()) {
    return *error = option_prefix + "markers=FILE.c3d|FILE.trc is required", false;
  }
  result->model_path = request.model_files.urdf;
  result->markerset_path = request.model_files.markerset;
  std::vector<std::string> links_only;
  std::map<std::string, double> marker_stiffness;
  if (!LoadModelAndCapture(c, inputs, result, &links_only, &marker_stiffness, error)) return false;
  if (!request.calibrate) WarnIfBadlyScaled(c, *result);
  if (!CheckExportRate(request.exports, request.rate > 0 ? request.rate : result->observations.rate, error)) {
    *error = request.markers + ": " + *error;
    return false;
  }
  if (request.calibrate && !CalibrateModel(c, links_only, marker_stiffness, result, error)) return false;
  if (!FitAndChooseLambda(c, result, error) || !Analyse(c, result, error)) return false;
  if (!RunRobotStageIfAsked(request, events, result, error)) return false;
  if (request.out.empty()) return true;
  // Before the fit's outputs, so that a path that cannot be written leaves no report behind.
  if (!request.clean_markers.empty()) {
    if (request.markers.empty()) return *error = option_prefix + "clean_markers needs a capture file", false;
    ObservationLoadOptions options;
    if (!LoadOptions(request, request.start, request.end, &options, error) ||
        !WriteCleanMarkers(request.markers, options, result->model, result->data_quality, request.clean_markers,
                           error)) {
      return false;
    }
  }
  if (!(result->robot_stage_ran ? WriteRobotStageOutputs(request, result, error)
                                 : WritePipelineOutputs(request, request.out, result, error))) {
    return false;
  }
  if (!request.dump_jacobian.empty() && result->fit.jacobian.rows() > 0 &&
      !WriteJacobianText(request.dump_jacobian, result->fit.jacobian, error)) {
    return false;
  }
  return true;
}

}  // namespace wavefit::core
