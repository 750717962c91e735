#pragma once

#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include <Eigen/SparseCore>

#include "core/analysis/auto_lambda.h"
#include "core/analysis/self_check.h"
#include "core/analysis/uncertainty.h"
#include "core/export/limit_mapping.h"
#include "core/export/motion_export.h"
#include "core/fit/fit.h"
#include "core/fit/fit_errors.h"
#include "core/fit/windowed_fit.h"
#include "core/io/marker_data.h"

namespace wavefit::core {

struct DataQuality;

/// What `wavefit fit` writes into its output directory, each file atomically:
/// trajectory.csv, trajectory_vel.csv, trajectory_acc.csv (on the frame times, or at
/// `output_rate` Hz when > 0), coefficients.json, report.json (with a "limits" section: per joint
/// statistics on the output grid, core/analysis/limits_report.h; and a "windows" section, one entry per
/// window of a windowed fit: frames, time span, rounds, functions, marker RMS, seconds; empty for
/// one window; and a "data_quality" section, core/analysis/data_quality.h), markers_fit.trc and the requested exports (core/export/motion_export.h).
struct FitOutputOptions {
  std::string directory;
  double output_rate = 0;  ///< Hz; 0: the marker frames.
  std::string markers_path;
  std::string model_path;
  std::string markerset_path;
  /// The paper's mapping into the joint ranges (§4), applied to the written trajectory files,
  /// the limits report and the export (not to coefficients.json or markers_fit.trc, which stay
  /// the fit's).
  LimitMapping limit_mapping = LimitMapping::kNone;
  /// Also write these files (unitree.csv, motion.npz, coordinates.mot) on the output grid.
  ExportOptions exports;
  /// Written as report.json "options_hash" when not empty: what the outputs were made from
  /// (the caller's hash of options and inputs), so a rerun can tell they are current.
  std::string options_hash;
  /// Each, when given (may be null), adds its report.json section: "lambda_selection" (the
  /// criterion over the grid and the chosen weight per window), "self_check" (the fill error per
  /// hidden span and overall, batch fit and per-frame IK) and "uncertainty" (per window the
  /// residual sigma and tr A, and the runs of samples above the threshold); the uncertainty also
  /// writes trajectory_std.csv (same times and columns as trajectory.csv). They must outlive
  /// the call.
  const AutoLambdaResult* lambda_selection = nullptr;
  const SelfCheckResult* self_check = nullptr;
  const Uncertainty* uncertainty = nullptr;
  /// The report.json "data_quality" section (core/analysis/data_quality.h) from this analysis; null:
  /// analysed here with the default options.
  const DataQuality* data_quality = nullptr;
  /// report.json's "options": each option's name and value as text (OptionValues), typed by the
  /// option table.
  std::vector<std::pair<std::string, std::string>> option_values;
  /// Called on report.json's content just before it is written, for sections of the caller's
  /// own (the robot stage's) or to keep figures of it; may be empty.
  std::function<void(nlohmann::json* report)> edit_report;
};

/// Times of the output grid: the frame times, or start, start + 1/rate, ... up to the end.
std::vector<double> OutputTimes(const Observations& observations, double output_rate);

/// RMS over time of the third derivative of the joint coordinates (DOFs 6...), rad/s^3, from
/// central differences of the analytic acceleration at `rate` Hz: the smoothness measure of
/// the comparison tables.
double RmsJerk(const Trajectory& trajectory, double rate);

/// Writes every output file of a fit; `errors` (may be null) receives the fit's errors as
/// reported. @returns false with a one-line error naming the file.
bool WriteFitOutputs(const kinematics::Model& model,
                     const Observations& observations,
                     const FitOptions& options,
                     const FitResult& result,
                     const std::vector<WindowSummary>& windows,
                     const FitOutputOptions& output,
                     FitErrors* errors,
                     std::string* error);

/// Writes a Jacobian (FitResult::jacobian) as text, atomically: a "# rows cols nonzeros" line,
/// then one "row col value" line per stored entry, row by row (the paper's Fig. 3-4 from it).
bool WriteJacobianText(const std::string& path,
                       const Eigen::SparseMatrix<double, Eigen::RowMajor>& jacobian,
                       std::string* error);

}  // namespace wavefit::core
