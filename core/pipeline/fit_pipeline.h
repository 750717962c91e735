#pragma once

// RunFitPipeline: one whole fit request, from the files to the outputs, in the steps `wavefit
// fit` has always taken: read the model and the capture, calibrate (if asked), fit (in windows),
// choose lambda (if auto), self-check, uncertainty, data quality, then write the outputs. The
// command line, the Python module, the batch (through the command line) and the benches all run
// this, so each front end gets every step.

#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/analysis/auto_lambda.h"
#include "core/analysis/data_quality.h"
#include "core/analysis/self_check.h"
#include "core/analysis/uncertainty.h"
#include "core/fit/fit_errors.h"
#include "core/fit/fit_result.h"
#include "core/fit/windowed_fit.h"
#include "core/io/marker_data.h"
#include "core/pipeline/fit_request.h"
#include "core/robot/robot_stage.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// How a note is meant: a step's progress line as it is, a remark about the inputs, a warning.
enum class NoteKind { kProgress, kRemark, kWarning };

/// What the pipeline tells as it goes. Every member may be empty.
struct FitPipelineEvents {
  /// Each round of a fit in one window (a windowed fit reports windows instead).
  std::function<void(const RoundSummary&)> on_round;
  std::function<void(const WindowSummary& window, int num_windows, double seconds_left)> on_window;
  /// One line for the user's terminal.
  std::function<void(const std::string& line, NoteKind kind)> on_note;
  /// A step's one-line summary (the calibration's), for standard output.
  std::function<void(const std::string& line)> on_summary;
};

/// Inputs already in memory, in place of the request's files (the Python module's).
struct FitPipelineInputs {
  const kinematics::Model* model = nullptr;  ///< Else request.model_files.
  const io::MarkerData* markers = nullptr;   ///< Else request.markers (then start/end apply).
};

struct FitPipelineResult {
  kinematics::Model model;  ///< The model fitted (calibrated when asked).
  Observations observations;
  FitOptions options;  ///< As fitted: lambda the chosen one with auto.
  FitResult fit;
  std::vector<WindowSummary> windows;
  AutoLambdaResult lambda_selection;  ///< With auto_lambda.
  SelfCheckResult self_check;         ///< With self_check > 0.
  Uncertainty uncertainty;            ///< With uncertainty.
  DataQuality data_quality;
  FitErrors errors;  ///< As report.json gives them (when outputs were written).
  std::vector<std::string> unmatched_labels, missing_markers;
  std::string model_path, markerset_path;  ///< Of the model fitted (the calibrated files).
  /// The robot stage (core/pipeline/robot_stage_outputs.h), when it ran.
  bool robot_stage_ran = false;
  RobotStageResult robot;
};

/// Runs `request` (valid: FitRequest::IsValid). Errors name options with `option_prefix`
/// ("--" for the command line). @returns false with a one-line error naming the file or option.
bool RunFitPipeline(const FitRequest& request,
                    const FitPipelineInputs& inputs,
                    const FitPipelineEvents& events,
                    const std::string& option_prefix,
                    FitPipelineResult* result,
                    std::string* error);

/// report.json and the other outputs of `result` into `directory` (as RunFitPipeline writes them
/// when request.out is set). @returns false with a one-line error naming the file.
/// `edit_report` as FitOutputOptions::edit_report.
bool WritePipelineOutputs(const FitRequest& request,
                          const std::string& directory,
                          FitPipelineResult* result,
                          std::string* error,
                          const std::function<void(nlohmann::json* report)>& edit_report = {});

}  // namespace wavefit::core
