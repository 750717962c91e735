// wavefit fit: recover a robot/performer joint trajectory from a marker capture.

#include <ceres/types.h>
#include <gflags/gflags.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <cstring>

#include "core/auto_lambda.h"
#include "core/data_quality.h"
#include "core/fit.h"
#include "core/fit_report.h"
#include "core/io/marker_matching.h"
#include "core/physics_report.h"
#include "core/scale_check.h"
#include "core/self_check.h"
#include "core/uncertainty.h"
#include "core/windowed_fit.h"
#include "tools/batch/options_hash.h"
#include "tools/command.h"
#include "tools/commands/calibrate_command.h"
#include "tools/field_names.h"
#include "tools/flags.h"
#include "tools/term_registry.h"

DEFINE_string(method, "wavelet", "wavelet (adaptive B-spline wavelets, the paper's method) | bspline (fixed B-splines at --level) | sequential (per-frame IK baseline).");
DEFINE_int32(coarse_level, -1, "Coarse level L: V^L holds 2^L + degree B-splines (11 cubic at L = 3), for clips (windows) of up to 5 s, one more per doubling of that; -1: the coarsest level whose knots are at most 0.08 s apart (6 for 5 s).");
DEFINE_int32(max_level, 8, "Wavelets of levels coarse_level <= j < max_level may be added.");
DEFINE_string(lambda, "1e-11", "Smoothness weight: lambda/2 * rate * integral of |d^m q/dt^m|^2 dt (physical time, per frame); auto: chosen per clip (per window) from 3.16e-13 to 1e-11 by cross-validation (--lambda_criterion), reported in report.json lambda_selection.");
DEFINE_string(lambda_criterion, "gcv", "With --lambda=auto: gcv (generalised cross-validation, Hutchinson trace) | held_out_spans (cross-validation over held-out 0.2 s spans of one marker, 1 fold of 10) | held_out_samples (interleaved single samples).");
DEFINE_int32(self_check, 0, "Hide N seeded spans of one marker (0.2-1 s) plus one whole-limb span (0.5 s), refit a copy and report the fill error of the batch fit and of the per-frame IK in report.json self_check (the written fit stays the full-data one); 0: off.");
DEFINE_bool(uncertainty, false, "Write trajectory_std.csv (per-DOF standard deviation from the Gauss-Newton covariance) and report.json uncertainty (batch methods).");
DEFINE_double(sigma_threshold_deg, 5, "With --uncertainty: list in report.json the samples of rotational DOFs whose standard deviation exceeds this, deg.");
DEFINE_double(velocity_lambda, 1e-8, "Weight of a weak velocity prior (per frame, physical time) that holds joints unseen at a clip's ends; 0: none.");
DEFINE_int32(smooth_order, 3, "Order m of the smoothness prior: 2 (acceleration) or 3 (jerk).");
DEFINE_double(coefficient_threshold, 1e-3, "Remove wavelets whose scaled coefficients are all below this (rad or m).");
DEFINE_double(tolerance_mm, 0, "Add wavelets where a frame's marker RMS exceeds this; 0: derived from the data's noise.");
DEFINE_double(min_improvement, 0.1, "Stop refining an interval whose error fell by less than this fraction in a round.");
DEFINE_int32(max_rounds, 12, "Maximum rounds of the adaptive loop.");
DEFINE_int32(round_iterations, 8, "Wavelet method: Ceres iterations per round while the active set changes (0: no cap); a last capped round is re-solved to convergence.");
DEFINE_string(trust_region, "levenberg_marquardt", "levenberg_marquardt | dogleg.");
DEFINE_string(dogleg, "traditional", "traditional | subspace (with --trust_region=dogleg).");
DEFINE_string(linear_solver, "sparse_normal_cholesky", "sparse_normal_cholesky | dense_qr | dense_normal_cholesky | cgnr | iterative_schur | sparse_schur.");
DEFINE_string(sparse_backend, "suite_sparse", "suite_sparse | eigen_sparse | cx_sparse.");
DEFINE_int32(max_iterations, 50, "Maximum Ceres iterations per solve.");
DEFINE_double(function_tolerance, 1e-5, "Ceres function tolerance.");
DEFINE_double(gradient_tolerance, 1e-10, "Ceres gradient tolerance.");
DEFINE_double(parameter_tolerance, 1e-8, "Ceres parameter tolerance.");
DEFINE_int32(num_threads, 1, "Threads for the kinematics and Ceres.");
DEFINE_string(robust_loss, "cauchy", "none | huber | cauchy: the batch fit's loss on the marker residuals (by reweighting the compressed frames, scaled from the capture's noise and each marker's residuals); given explicitly, also the per-frame IK's.");
DEFINE_double(robust_scale_mm, 20, "Scale of the per-frame IK's robust loss (and of the batch fit's with --compress_frames=false), mm.");
DEFINE_string(initial_guess, "sequential", "Start of the batch solve: sequential (per-frame IK with limb restarts, projected) | rigid (the paper's: rigid-fit base, joints at zero).");
DEFINE_int32(restarts, 8, "Random restarts of each limb chain in per-frame IK (first frame and frames whose error jumps); 0: none.");
DEFINE_bool(compress_frames, true, "Compress each frame's marker residuals to one per chain (same cost, gradient and Gauss-Newton matrix; faster); off with a robust loss or a non-chain layout.");
DEFINE_bool(lift_levels, true, "Solve complete wavelet levels as the equivalent finer B-splines (same subspace and minimum, sparser J^T J; off with --dump_jacobian).");
DEFINE_bool(refine_initial_guess, false, "Wavelet method: refine the basis on the projected sequential guess before the first solve (fewer rounds on clean captures; less robust under heavy occlusion).");
DEFINE_string(block_layout, "chain", "Ceres parameter blocks: chain (per basis function and kinematic chain) | function (all DOFs of a function) | dof.");
DEFINE_string(dump_jacobian, "", "Write Ceres' Jacobian at the batch solution to FILE as 'row col value' lines (paper Fig. 3-4).");
DEFINE_string(limit_mapping, "none", "none | scale: after the fit, scale and translate each joint trajectory whose range exceeds its URDF limits into them (the paper's §4), in the written trajectory files and the export.");
DEFINE_string(export, "", "Comma-separated files to write besides the trajectory, at --rate: unitree_csv (DIR/unitree.csv: root xyz, root quaternion, joint positions in URDF order; no header), mjlab_npz (DIR/motion.npz: BeyondMimic / mjlab motion with body poses and velocities), opensim_mot (DIR/coordinates.mot: OpenSim coordinates in degrees).");
DEFINE_string(quat_order, "xyzw", "xyzw | wxyz: the root quaternion's order in unitree_csv (ProtoMotions reads wxyz).");
DEFINE_string(body_order, "depth_first", "depth_first | breadth_first: the bodies' order in mjlab_npz (MuJoCo's or Isaac Lab's).");
DEFINE_bool(calibrate, false, "Calibrate the performer first (as wavefit calibrate: scales and marker offsets, on --calibration_markers or else the fitted clip), write model.urdf, markerset.csv and calibration.json into --out, then fit with the calibrated model.");
DEFINE_string(calibration_markers, "", "With --calibrate: separate calibration trials (static or range of motion, .c3d/.trc, each used whole; several comma-separated, calibrated in turn: static.trc,rom.trc) instead of the fitted clip. Offsets a links-only --markerset leaves empty are placed on the last, with the first of several as the neutral standing pose (when it stands still).");
DEFINE_double(window_seconds, 10, "Clips longer than this are fitted in overlapping windows of at most this length, s, stitched C^2 (bounded memory, flat time per frame); 0: one window.");
DEFINE_double(window_overlap_seconds, 1, "Overlap of neighbouring windows, s, over which they are blended; > 0 and < --window_seconds / 2.");
DEFINE_bool(print_options_hash, false, "Print the hash of the options and input files that report.json keeps as options_hash, and exit (how wavefit batch --resume tells current outputs).");
DEFINE_string(clean_markers, "", "Also write the capture, all its markers, as TRC to FILE with the label swaps the data-quality report found undone and its outliers removed.");
DEFINE_double(rate, 0, "Output rate of the trajectory files, Hz (e.g. a robot's control rate); 0: the marker frames.");

namespace wavefit::tools {
namespace {

std::string Upper(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::toupper(c); });
  return text;
}

// Flags of the residual terms, made at start-up from their registrations.
void RegisterTermFlags() {
  for (const auto& term : RegisteredTerms()) {
    for (const auto& flag : term.flags) {
      auto* current = new std::string(flag.default_value);
      auto* defaults = new std::string(flag.default_value);
      // gflags keeps the name, help and storage pointers for the life of the program; the
      // registerer itself is only the act of registering.
      gflags::FlagRegisterer registerer(strdup(flag.name.c_str()), strdup(flag.help.c_str()), __FILE__, current,
                                        defaults);
    }
  }
}

// Which flag sets which option field. The library names fields in its errors
// ("basis.coarse_level must be 0..12"); the user set a flag, so the message names the flag.
struct FlagField {
  const char* flag;
  const char* field;
};
constexpr FlagField kFlagFields[] = {
    {"degree", "basis.degree"},
    {"coarse_level", "basis.coarse_level"},
    {"max_level", "basis.max_level"},
    {"level", "basis.bspline_level"},
    {"lambda", "prior.lambda"},
    {"smooth_order", "prior.order"},
    {"velocity_lambda", "prior.velocity_lambda"},
    {"coefficient_threshold", "refinement.coefficient_threshold"},
    {"tolerance_mm", "refinement.tolerance_m"},
    {"min_improvement", "refinement.min_improvement"},
    {"max_rounds", "refinement.max_rounds"},
    {"round_iterations", "refinement.round_iterations"},
    {"restarts", "frame_ik.restarts"},
    {"robust_scale_mm", "marker_loss.scale_m"},
    {"num_threads", "solver.num_threads"},
    {"dump_jacobian", "compute_jacobian"},
    {"window_seconds", "window_seconds"},
    {"window_overlap_seconds", "overlap_seconds"},
};

std::string InFlagTerms(const std::string& message) {
  return RenameFields(message, [](const std::string& word) {
    for (const FlagField& entry : kFlagFields) {
      if (word == entry.field) return std::string("--") + entry.flag;
    }
    return word;
  });
}

bool SolverOptionsFromFlags(ceres::Solver::Options* solver, std::string* error) {
  if (!ceres::StringToTrustRegionStrategyType(Upper(FLAGS_trust_region), &solver->trust_region_strategy_type)) {
    *error = "--trust_region must be levenberg_marquardt or dogleg, got '" + FLAGS_trust_region + "'";
    return false;
  }
  if (!ceres::StringToDoglegType(Upper(FLAGS_dogleg) + "_DOGLEG", &solver->dogleg_type)) {
    *error = "--dogleg must be traditional or subspace, got '" + FLAGS_dogleg + "'";
    return false;
  }
  if (FLAGS_max_iterations < 1) {
    *error = "--max_iterations must be >= 1";
    return false;
  }
  solver->max_num_iterations = FLAGS_max_iterations;
  solver->function_tolerance = FLAGS_function_tolerance;
  solver->gradient_tolerance = FLAGS_gradient_tolerance;
  solver->parameter_tolerance = FLAGS_parameter_tolerance;
  return true;
}

bool OptionsFromFlags(core::FitOptions* options, std::string* error) {
  if (!core::ParseMethod(FLAGS_method, &options->method)) {
    *error = "--method must be wavelet, bspline or sequential, got '" + FLAGS_method + "'";
    return false;
  }
  if (!core::ParseBlockLayout(FLAGS_block_layout, &options->solver.block_layout)) {
    *error = "--block_layout must be chain, function or dof, got '" + FLAGS_block_layout + "'";
    return false;
  }
  if (!core::ParseInitialGuess(FLAGS_initial_guess, &options->initial_guess)) {
    *error = "--initial_guess must be sequential or rigid, got '" + FLAGS_initial_guess + "'";
    return false;
  }
  core::RobustLossOptions loss;
  if (!core::ParseLossType(FLAGS_robust_loss, &loss.type)) {
    *error = "--robust_loss must be none, huber or cauchy, got '" + FLAGS_robust_loss + "'";
    return false;
  }
  loss.scale_m = FLAGS_robust_scale_mm * 1e-3;
  if (FLAGS_self_check < 0 || FLAGS_self_check > 1000) {
    *error = "--self_check must be 0..1000 spans, got " + std::to_string(FLAGS_self_check);
    return false;
  }
  if (FLAGS_seed < 0) {
    *error = "--seed must be >= 0";
    return false;
  }
  options->basis.degree = FLAGS_degree;
  options->basis.coarse_level = FLAGS_coarse_level;
  options->basis.max_level = FLAGS_max_level;
  options->basis.bspline_level = FLAGS_level;
  options->basis.lift_complete_levels = FLAGS_lift_levels;
  if (FLAGS_lambda != "auto") {
    char* end = nullptr;
    options->prior.lambda = std::strtod(FLAGS_lambda.c_str(), &end);
    if (FLAGS_lambda.empty() || *end != '\0') {
      *error = "--lambda must be a number or auto, got '" + FLAGS_lambda + "'";
      return false;
    }
  }
  options->prior.order = FLAGS_smooth_order;
  options->prior.velocity_lambda = FLAGS_velocity_lambda;
  options->refinement.coefficient_threshold = FLAGS_coefficient_threshold;
  options->refinement.tolerance_m = FLAGS_tolerance_mm * 1e-3;
  options->refinement.min_improvement = FLAGS_min_improvement;
  options->refinement.max_rounds = FLAGS_max_rounds;
  options->refinement.round_iterations = FLAGS_round_iterations;
  options->refinement.refine_initial_guess = FLAGS_refine_initial_guess;
  options->solver.num_threads = FLAGS_num_threads;
  options->solver.compress_frames = FLAGS_compress_frames;
  options->marker_loss = loss;
  options->compute_jacobian = !FLAGS_dump_jacobian.empty();

  ceres::Solver::Options& solver = options->solver.ceres;
  const std::string linear = Upper(FLAGS_linear_solver);
  if (linear == "DENSE_SCHUR" || !ceres::StringToLinearSolverType(linear, &solver.linear_solver_type)) {
    *error = "--linear_solver must be sparse_normal_cholesky, dense_qr, dense_normal_cholesky, cgnr, "
             "iterative_schur or sparse_schur, got '" + FLAGS_linear_solver + "'";
    return false;
  }
  if (!ceres::StringToSparseLinearAlgebraLibraryType(Upper(FLAGS_sparse_backend),
                                                    &solver.sparse_linear_algebra_library_type) ||
      FLAGS_sparse_backend == "no_sparse") {
    *error = "--sparse_backend must be suite_sparse, eigen_sparse or cx_sparse, got '" + FLAGS_sparse_backend + "'";
    return false;
  }
  if (!SolverOptionsFromFlags(&solver, error)) return false;
  // The per-frame IK shares the trust region and tolerances; its linear solver stays dense.
  options->frame_ik.restarts = FLAGS_restarts;
  options->frame_ik.seed = static_cast<uint32_t>(FLAGS_seed);
  // The per-frame IK keeps its plain least squares unless a loss is asked for: the sequential
  // baseline is the per-frame IK of the paper.
  if (!gflags::GetCommandLineFlagInfoOrDie("robust_loss").is_default) options->frame_ik.loss = loss;
  if (!SolverOptionsFromFlags(&options->frame_ik.solver, error)) return false;
  if (!(FLAGS_rate >= 0) || FLAGS_rate > 1e5) {
    *error = "--rate must be between 0 and 100000 Hz";
    return false;
  }
  TermFlagValues values;
  for (const auto& term : RegisteredTerms()) {
    for (const auto& flag : term.flags) gflags::GetCommandLineOption(flag.name.c_str(), &values[flag.name]);
  }
  if (!CreateTerms(values, &options->terms, error)) return false;
  if (!options->IsValid(error)) {
    *error = InFlagTerms(*error);
    return false;
  }
  return true;
}

std::vector<std::string> FitSharedFlags() {
  std::vector<std::string> flags = {"markers", "model", "markerset", "out", "scale", "link_scales", "marker_map",
                                    "start", "end", "seed", "degree", "level", "clean_markers"};
  for (const char* flag : kCalibrationFlags) flags.push_back(flag);
  return flags;
}

// A robot model used on a human capture without its scales fits at several times the marker error
// it could reach, with nothing else to tell the user why.
void WarnIfBadlyScaled(const std::string& command, const kinematics::Model& model, const core::Observations& observations) {
  const std::vector<core::SegmentScale> segments = core::CompareMarkerDistances(model, observations);
  if (!core::IsBadlyScaled(segments)) return;
  const std::vector<core::SegmentScale> bad = core::BadlyScaledSegments(segments);
  std::string worst;
  for (size_t i = 0; i < bad.size() && i < 4; ++i) {
    char entry[96];
    std::snprintf(entry, sizeof(entry), "%s%s x%.2f", i == 0 ? "" : ", ", bad[i].body.c_str(), bad[i].ratio);
    worst += entry;
  }
  std::fprintf(stderr,
               "wavefit %s: warning: the capture's marker distances differ from the model's by more than 10 %% on %zu "
               "segment(s) (capture/model: %s): scale the model (--link_scales=FILE, --scale) or calibrate it "
               "(--calibrate)\n",
               command.c_str(), bad.size(), worst.c_str());
}

bool WindowOptionsFromFlags(core::WindowOptions* options, std::string* error) {
  options->window_seconds = FLAGS_window_seconds;
  options->overlap_seconds = FLAGS_window_overlap_seconds;
  if (options->IsValid(error)) return true;
  *error = InFlagTerms(*error);
  return false;
}

int RunFit(const std::vector<std::string>& args) {
  const std::string kName = "fit";
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (FLAGS_markers.empty()) return Fail(kName, "--markers=FILE.c3d|FILE.trc is required");
  if (FLAGS_out.empty()) return Fail(kName, "--out=DIR is required");
  const std::string options_hash = CommandOptionsHash(kName, {"out", "dump_jacobian", "print_options_hash", "clean_markers"});
  if (FLAGS_print_options_hash) return std::printf("%s\n", options_hash.c_str()) > 0 ? 0 : 1;
  std::string error;
  core::FitOptions options;
  if (!OptionsFromFlags(&options, &error)) return Fail(kName, error);
  core::WindowOptions window_options;
  if (!WindowOptionsFromFlags(&window_options, &error)) return Fail(kName, error);
  core::LimitMapping limit_mapping = core::LimitMapping::kNone;
  if (!core::ParseLimitMapping(FLAGS_limit_mapping, &limit_mapping)) {
    return Fail(kName, "--limit_mapping must be none or scale, got '" + FLAGS_limit_mapping + "'");
  }
  core::ExportOptions exports;
  std::string bad_export;
  if (!core::ParseExportList(FLAGS_export, &exports.formats, &bad_export)) {
    return Fail(kName, "--export takes unitree_csv, mjlab_npz, opensim_mot or none, got '" + bad_export + "' in '" +
                           FLAGS_export + "'");
  }
  if (!core::ParseQuaternionOrder(FLAGS_quat_order, &exports.quat_order)) {
    return Fail(kName, "--quat_order must be xyzw or wxyz, got '" + FLAGS_quat_order + "'");
  }
  if (!core::ParseBodyOrder(FLAGS_body_order, &exports.body_order)) {
    return Fail(kName, "--body_order must be depth_first or breadth_first, got '" + FLAGS_body_order + "'");
  }

  if (!FLAGS_calibration_markers.empty() && !FLAGS_calibrate) {
    return Fail(kName, "--calibration_markers needs --calibrate");
  }
  core::CalibrationOptions calibration;
  if (FLAGS_calibrate) {
    calibration.ik = options.frame_ik;
    calibration.num_threads = options.solver.num_threads;
    if (!CalibrationOptionsFromFlags(&calibration, &error)) return Fail(kName, error);
  }

  kinematics::Model model;
  // With --calibrate, markers whose offsets the set leaves empty are placed first (core/marker_placement.h).
  std::vector<std::string> links_only;
  if (!LoadModelFromFlags(kName, /*require_markerset=*/true, &model, &error, FLAGS_calibrate ? &links_only : nullptr)) {
    return Fail(kName, error);
  }

  // The marker data is freed on return: the observations hold what the fit needs, compactly.
  core::Observations observations;
  if (!LoadObservationsFromFlags(kName, FLAGS_markers, FLAGS_start, FLAGS_end, model, &observations, &error)) {
    return Fail(kName, error);
  }
  if (!FLAGS_calibrate) WarnIfBadlyScaled(kName, model, observations);
  if (!core::CheckExportRate(exports, FLAGS_rate > 0 ? FLAGS_rate : observations.rate, &error)) {
    return Fail(kName, FLAGS_markers + ": " + error);
  }

  std::string model_path = FLAGS_model, markerset_path = FLAGS_markerset;
  if (FLAGS_calibrate) {
    // Trials in order, e.g. a static trial for the offsets and scales, then a range of motion for
    // the joint centres; each calibration starts from the last one's model.
    std::vector<std::string> sources;
    std::vector<core::Observations> trials;
    std::stringstream list(FLAGS_calibration_markers);
    for (std::string path; std::getline(list, path, ',');) {
      if (path.empty()) return Fail(kName, "--calibration_markers: empty file name in '" + FLAGS_calibration_markers + "'");
      core::Observations trial;
      if (!LoadObservationsFromFlags(kName, path, 0, -1, model, &trial, &error)) return Fail(kName, error);
      sources.push_back(path);
      trials.push_back(std::move(trial));
    }
    if (sources.empty()) {
      sources.push_back(FLAGS_markers);
      trials.push_back(observations);
    }
    // Offsets left empty are placed on the last trial (a moving one, by the order above), with
    // the first of several as the neutral standing pose when it stands.
    const bool neutral = trials.size() > 1;
    if (!links_only.empty() &&
        !PlaceLinksOnlyMarkers(kName, sources.back(), trials.back(), neutral ? sources.front() : "",
                               neutral ? trials.front() : core::Observations(), links_only, calibration.ik, &model,
                               &error)) {
      return Fail(kName, error);
    }
    for (size_t t = 0; t < trials.size(); ++t) {
      if (!CalibrateAndWrite(kName, sources[t], trials[t], calibration, FLAGS_out, &model, &error)) {
        return Fail(kName, error);
      }
    }
    model_path = FLAGS_out + "/model.urdf";
    markerset_path = FLAGS_out + "/markerset.csv";
  }

  const bool windowed =
      options.method != core::Method::kSequential && core::PlanWindows(observations, window_options).size() > 1;
  // A long clip reports one line per window; a short one a line per round.
  window_options.on_window = [](const core::WindowSummary& window, int num_windows, double seconds_left) {
    std::fprintf(stderr,
                 "window %d/%d: %.2f-%.2f s, %d rounds, %d functions, marker RMS %.2f mm, %.1f s, about %.0f s left\n",
                 window.index + 1, num_windows, window.start_time, window.end_time, window.rounds, window.functions,
                 window.marker_rms_m * 1e3, window.seconds, seconds_left);
  };
  if (!windowed) {
    options.on_round = [](const core::RoundSummary& round) {
      std::string levels;
      for (int count : round.functions_per_level) levels += (levels.empty() ? "" : "+") + std::to_string(count);
      std::fprintf(stderr,
                   "round %d: functions %d (%s), +%d -%d, cost %.6g, marker RMS %.2f mm, %d iterations, %.2f s\n",
                   round.round, round.num_functions, levels.c_str(), round.added, round.removed, round.cost,
                   round.marker_rms_m * 1e3, round.iterations, round.seconds);
    };
  }
  core::FitResult result;
  std::vector<core::WindowSummary> windows;
  if (!core::FitTrajectoryWindowed(model, observations, options, window_options, &result, &windows, &error)) {
    return Fail(kName, FLAGS_markers + ": " + InFlagTerms(error));
  }
  core::AutoLambdaResult lambda_selection;
  if (FLAGS_lambda == "auto") {
    core::AutoLambdaOptions auto_options;
    if (!core::ParseLambdaCriterion(FLAGS_lambda_criterion, &auto_options.criterion)) {
      return Fail(kName, "--lambda_criterion must be held_out_spans, held_out_samples or gcv, got '" + FLAGS_lambda_criterion + "'");
    }
    if (!core::ApplyAutoLambda(model, observations, options, window_options, auto_options, &result,
                               &lambda_selection, &error)) {
      return Fail(kName, FLAGS_markers + ": --lambda=auto: " + error);
    }
    for (const core::LambdaSelection& window : lambda_selection.windows) {
      std::fprintf(stderr, "lambda=auto: %.3g (%.2f-%.2f s), %.2f s\n", window.lambda, window.start_time,
                   window.end_time, lambda_selection.seconds);
    }
    // The self-check and the uncertainty describe the fit written: at the chosen weight (the
    // geometric mean of the windows' for a refit over windows).
    double log_sum = 0;
    for (const core::LambdaSelection& window : lambda_selection.windows) log_sum += std::log(window.lambda);
    if (lambda_selection.windows.size() == 1) options.prior.lambda = lambda_selection.windows.front().lambda;
    else options.prior.lambda = std::exp(log_sum / lambda_selection.windows.size());
  }
  core::SelfCheckResult self_check;
  if (FLAGS_self_check > 0) {
    core::SelfCheckOptions check_options;
    check_options.marker_spans = FLAGS_self_check;
    check_options.seed = static_cast<uint32_t>(FLAGS_seed);
    if (!core::RunSelfCheck(model, observations, options, window_options, check_options, &self_check, &error)) {
      return Fail(kName, FLAGS_markers + ": " + error);
    }
    std::fprintf(stderr, "self-check: %zu spans, %d hidden samples: fill error %.2f mm (%s), %.2f mm (per-frame IK), %.1f s\n",
                 self_check.spans.size(), self_check.samples, self_check.fit_rms_m * 1e3,
                 core::MethodName(options.method).c_str(), self_check.ik_rms_m * 1e3, self_check.seconds);
  }
  core::Uncertainty uncertainty;
  if (FLAGS_uncertainty) {
    core::UncertaintyOptions uncertainty_options;
    uncertainty_options.threshold_rad = FLAGS_sigma_threshold_deg * M_PI / 180;
    if (!(uncertainty_options.threshold_rad > 0)) return Fail(kName, "--sigma_threshold_deg must be > 0");
    if (!core::ComputeUncertainty(model, observations, options, window_options, result,
                                  core::OutputTimes(observations, FLAGS_rate), uncertainty_options, &uncertainty,
                                  &error)) {
      return Fail(kName, FLAGS_markers + ": --uncertainty: " + error);
    }
    std::fprintf(stderr, "uncertainty: %zu spans above %.1f deg, %.2f s\n", uncertainty.above_threshold.size(),
                 FLAGS_sigma_threshold_deg, uncertainty.seconds);
  }
  core::FitOutputOptions output;
  if (FLAGS_lambda == "auto") output.lambda_selection = &lambda_selection;
  if (FLAGS_self_check > 0) output.self_check = &self_check;
  if (FLAGS_uncertainty) output.uncertainty = &uncertainty;
  output.directory = FLAGS_out;
  output.output_rate = FLAGS_rate;
  output.markers_path = FLAGS_markers;
  output.model_path = model_path;
  output.markerset_path = markerset_path;
  output.limit_mapping = limit_mapping;
  output.exports = exports;
  output.options_hash = options_hash;
  const core::DataQuality quality =
      core::AnalyseDataQuality(model, observations, result.trajectory->Evaluate(observations.times, 0));
  output.data_quality = &quality;
  // Before the fit's outputs, so that a path that cannot be written leaves no report behind.
  if (!FLAGS_clean_markers.empty()) {
    core::ObservationLoadOptions load_options;
    load_options.start = FLAGS_start;
    load_options.end = FLAGS_end;
    if (!FLAGS_marker_map.empty() && !io::ReadMarkerMap(FLAGS_marker_map, &load_options.file_to_model, &error)) {
      return Fail(kName, error);
    }
    if (!core::WriteCleanMarkers(FLAGS_markers, load_options, model, quality, FLAGS_clean_markers, &error)) {
      return Fail(kName, error);
    }
  }
  core::FitErrors errors;
  if (!core::WriteFitOutputs(model, observations, options, result, windows, output, &errors, &error)) {
    return Fail(kName, error);
  }
  if (!FLAGS_dump_jacobian.empty() && result.jacobian.rows() > 0 && !core::WriteJacobianText(FLAGS_dump_jacobian, result.jacobian, &error)) {
    return Fail(kName, error);
  }
  std::fputs(core::DataQualitySummary(model, observations, quality).c_str(), stdout);
  std::printf("%s: %d frames%s, %d observations, marker RMS %.2f mm, max %.1f mm, %d Ceres iterations, %.2f s -> %s/\n",
              core::MethodName(options.method).c_str(), observations.num_frames(),
              windows.empty() ? "" : (" in " + std::to_string(windows.size()) + " windows").c_str(),
              errors.observations,
              errors.marker_rms_m * 1e3, errors.max_error_m * 1e3, result.iterations, result.total_seconds,
              FLAGS_out.c_str());
  const std::string physics = core::ReadPhysicsSummary(FLAGS_out + "/report.json");
  if (!physics.empty()) std::printf("%s\n", physics.c_str());
  return 0;
}

WAVEFIT_REGISTER_COMMAND(fit, Command{
    "fit",
    "Fit a joint trajectory to a marker capture (batch wavelet, B-spline or sequential IK).",
    "--markers=FILE.c3d|FILE.trc --model=FILE.urdf --markerset=FILE.csv --out=DIR [flags]",
    __FILE__,
    FitSharedFlags(),
    &RunFit,
    &RegisterTermFlags});

}  // namespace
}  // namespace wavefit::tools
