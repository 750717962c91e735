#pragma once

// A whole fit request: the input files, what to fit and how, the analyses to run on the fit and
// the outputs to write. `wavefit fit`'s flags and the Python keywords set it through the option
// table (core/pipeline/option_table.h); RunFitPipeline (core/pipeline/fit_pipeline.h) runs it.
// The defaults here are the only ones: the table shows them, it does not repeat them.

#include <cstdint>
#include <string>
#include <vector>

#include "core/analysis/auto_lambda.h"
#include "core/export/limit_mapping.h"
#include "core/export/motion_export.h"
#include "core/fit/fit_options.h"
#include "core/fit/model_files.h"
#include "core/fit/windowed_fit.h"
#include "core/robot/robot_stage.h"
#include "core/setup/calibration.h"

namespace wavefit::core {

struct FitRequest {
  // The inputs.
  std::string markers;     ///< The capture (.c3d or .trc).
  ModelFiles model_files;  ///< URDF, uniform and per-link scales, marker set.
  std::string marker_map;  ///< CSV renaming the capture's labels (file_label,model_marker).
  double start = 0;        ///< Start of the time window used, s from the first frame.
  double end = -1;         ///< End of the window, s; negative: to the end.

  // The fit.
  FitOptions fit;
  WindowOptions window;
  bool auto_lambda = false;  ///< Choose fit.prior.lambda per clip (per window), AutoLambdaOptions.
  AutoLambdaOptions lambda;

  // The model set-up: calibrate the performer before the fit.
  bool calibrate = false;
  /// Trials calibrated on in turn (each used whole); empty: the fitted clip.
  std::vector<std::string> calibration_markers;
  CalibrationOptions calibration;

  // The robot stage: the fit of a scaled model re-solved on the unscaled robot
  // (core/robot/robot_stage.h).
  RobotStageOptions robot;

  // The analyses of the fit.
  int self_check = 0;  ///< Hidden spans of one marker (plus one whole-limb span); 0: none.
  bool uncertainty = false;
  double sigma_threshold_rad = 5 * 3.14159265358979323846 / 180;

  // The outputs.
  std::string out;   ///< Directory of the files; empty: none written (a library caller's fit).
  double rate = 0;   ///< Hz of the trajectory files and exports; 0: the marker frames.
  LimitMapping limit_mapping = LimitMapping::kNone;
  ExportOptions exports;
  std::string clean_markers;  ///< Also write the cleaned capture here (TRC).
  std::string dump_jacobian;  ///< Also write Ceres' Jacobian at the solution here.
  /// Written as report.json "options_hash" when not empty (how `wavefit batch --resume` tells
  /// current outputs).
  std::string options_hash;

  /// Errors name the option as the table does, after `prefix` ("--calibrate_scales ...").
  bool IsValid(std::string* error, const std::string& prefix = "") const;
};

}  // namespace wavefit::core
