#pragma once

#include <ceres/solver.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/observations.h"
#include "core/trajectory.h"
#include "kinematics/model.h"
#include "residuals/residual_term.h"

namespace wavefit::core {

/// How the trajectory is recovered.
enum class Method {
  kWavelet,     ///< The paper's method: coarse B-splines plus adaptively chosen wavelets (§3.3).
  kBSpline,     ///< A fixed B-spline basis at one level (the paper's green curve, Fig. 5).
  kSequential,  ///< Per-frame IK of eq. (2), warm-started, then interpolated (the baseline).
};
bool ParseMethod(const std::string& text, Method* method);
std::string MethodName(Method method);

/// How the coefficients are split into Ceres parameter blocks (see CoefficientLayout).
enum class BlockLayout {
  kFunction,  ///< One block per basis function holding every DOF.
  kChain,     ///< One block per basis function and kinematic chain (the default, measured).
  kDof,       ///< One block per basis function and DOF.
};
bool ParseBlockLayout(const std::string& text, BlockLayout* layout);

/// The DOF partition of a layout for `model`.
std::vector<std::vector<int>> LayoutChains(const kinematics::Model& model, BlockLayout layout);

/// Where the batch solve starts.
enum class InitialGuess {
  kRigid,       ///< The paper's: base from a rigid fit of the root markers, joints at zero.
  kSequential,  ///< The sequential IK (with limb restarts) projected onto the basis.
};

struct FitOptions {
  FitOptions();

  InitialGuess initial_guess = InitialGuess::kSequential;
  /// Random restarts of each limb chain in the per-frame IK (first frame, and frames whose error
  /// jumps), against local minima far from the start.
  int restarts = 8;
  uint32_t seed = 1;

  BlockLayout block_layout = BlockLayout::kChain;
  /// Give Ceres each frame's markers compressed to one residual per chain (FrameResidual: the
  /// same cost, gradient and Gauss-Newton matrix, fewer rows) instead of one per observation.
  /// Needs the chain layout and no robust loss; otherwise MarkerResidual is used.
  bool compress_frames = true;
  /// Solve each round in an equivalent basis: when every wavelet of levels L..J-1 is active,
  /// the coarse B-splines and those wavelets span V^J exactly, so they are replaced by the
  /// 2^J + m B-splines of V^J (local support: a frame touches m + 1 of them instead of the
  /// m + 1 + (all overlapping wavelets)), and converted back after the solve. Same subspace,
  /// same minimum; far fewer nonzeros in J^T J. Off with dump_jacobian (which shows the
  /// paper's wavelet structure).
  bool lift_complete_levels = true;
  /// Method::kWavelet with the sequential initial guess: before the first solve, refine the
  /// basis on the projected guess (a frame while the projection fits worse than the tolerance
  /// and than the per-frame IK by 10 %), re-projecting instead of solving. Fewer rounds (a 5 s
  /// clip: 3 instead of 143 Ceres iterations, 2.2x less CPU), but the solve then starts from the
  /// IK's own glitches: under heavy occlusion (a 3 s clip, 25 % missing and a limb dropout) it
  /// ended at 6.9 deg joint RMS instead of 0.8. Off by default.
  bool refine_initial_guess = false;

  Method method = Method::kWavelet;
  int degree = 3;            ///< B-spline degree m of the basis (1..5).
  /// L: V^L(m) holds the coarse B-splines (11 cubic at L = 3), for a clip of up to 5 s; a
  /// longer clip (one window of it) uses L + ceil(log2(duration / 5 s)), so that the coarse
  /// knots stay about as far apart in seconds (capped at 12).
  int coarse_level = 3;
  /// K: wavelets of levels L <= j < K may be added (span V^K); shifted like L (capped at 14).
  int max_level = 8;
  int bspline_level = 5;     ///< Level of the fixed basis for Method::kBSpline.
  /// Smoothness weight in physical time: the prior is lambda/2 * rate * int |d^m q/dt^m|^2 dt,
  /// i.e. per frame, so one value smooths clips of any length and rate alike.
  double lambda = 1e-11;
  int smooth_order = 3;      ///< m of eq. (4): 2 (acceleration) or 3 (jerk).
  /// Weight of a weak first-derivative prior, velocity_lambda/2 * rate * int |dq/dt|^2 dt, that
  /// keeps joints with no data at the end of a clip from drifting (0: none).
  double velocity_lambda = 1e-8;
  /// Wavelets whose scaled coefficients are all below this (rad or m) are removed.
  double coefficient_threshold = 1e-3;
  /// Per-frame marker RMS above which wavelets are added; <= 0: derived from the data's noise.
  double tolerance_mm = 0;
  /// An interval refined in the last round whose error fell by less than this fraction is not
  /// refined again: the remaining error is model error, not missing resolution (paper §4).
  double min_improvement = 0.1;
  int max_rounds = 12;
  std::string robust_loss = "none";  ///< none | huber | cauchy, on each marker residual.
  double robust_scale_mm = 20;
  int num_threads = 1;
  /// Ceres settings of every solve (trust region, linear solver, tolerances, iterations).
  ceres::Solver::Options solver;
  /// Extra residual plug-ins (joint soft limits, ...), added in every round.
  std::vector<std::shared_ptr<const residuals::ResidualTerm>> terms;
  /// When non-empty, FitResult::jacobian receives Ceres' Jacobian at the batch solution
  /// (the caller writes it to this path; see `wavefit fit --dump_jacobian`).
  std::string dump_jacobian;
  /// Called after every round of the adaptive loop (and the single solve of kBSpline).
  std::function<void(const struct RoundSummary&)> on_round;
  /// The floating base's rotation vectors are unwrapped (|r| may exceed pi) starting from the
  /// equivalent nearest this; the windowed fit passes the previous window's value so that
  /// neighbouring windows agree on the branch.
  Eigen::Vector3d base_rotation_reference = Eigen::Vector3d::Zero();

  bool IsValid(std::string* error) const;
};

struct RoundSummary {
  int round = 0;
  /// Active functions per level: [0] the coarse B-splines, [1 + j - L] wavelets of level j.
  std::vector<int> functions_per_level;
  int num_functions = 0;
  int added = 0;    ///< Wavelets added before this round's solve.
  int removed = 0;  ///< Wavelets removed before this round's solve.
  double cost = 0;  ///< Ceres' final cost (1/2 sum of squares, incl. the prior).
  double marker_rms_m = 0;
  double seconds = 0;
  int iterations = 0;
  std::string termination;
};

/// One window of a windowed fit (core/windowed_fit.h).
struct WindowSummary {
  int index = 0;            ///< 0-based
  int first_frame = 0;      ///< Frames of the clip in the window, inclusive.
  int last_frame = 0;
  double start_time = 0;    ///< s
  double end_time = 0;      ///< s
  int rounds = 0;
  int iterations = 0;
  int functions = 0;        ///< Active basis functions at the end.
  double marker_rms_m = 0;  ///< The window's own fit over its frames.
  double seconds = 0;
};

struct FitResult {
  Trajectory trajectory;
  std::vector<RoundSummary> rounds;
  /// The round whose solution is the result: the last, unless a later round ended more than
  /// 1 % worse in marker RMS than an earlier one (then the best).
  int best_round = 0;
  int iterations = 0;          ///< Ceres iterations over all solves.
  double solver_seconds = 0;   ///< Time inside Ceres.
  double total_seconds = 0;
  std::string termination;     ///< Of the last solve.
  double final_cost = 0;
  double tolerance_m = 0;      ///< The tolerance the adaptive loop used.
  /// Sequential: frames where some DOF had no visible marker depending on it (filled by cubic
  /// interpolation of the recovered coordinates).
  std::vector<int> underdetermined_frames;
  /// Batch methods with FitOptions::dump_jacobian: "row col value" lines of J at the solution.
  std::string jacobian;
  /// Windowed fits: one entry per window (rounds then holds every window's rounds in order).
  std::vector<WindowSummary> windows;
};

/// Recovers q(t) from the observations (paper eq. 5). Never aborts on non-convergence: the
/// summary says how each solve ended. @returns false with a one-line error only for input that
/// cannot be fitted (no frame with a body of 3 visible markers, invalid options).
bool FitTrajectory(const kinematics::Model& model,
                   const Observations& observations,
                   const FitOptions& options,
                   FitResult* result,
                   std::string* error);

/// How well a trajectory reproduces the observations.
struct FitErrors {
  double marker_rms_m = 0;               ///< Over all visible observations.
  double max_error_m = 0;
  std::vector<double> per_frame_rms_m;   ///< Marker RMS of each frame (0 without observations).
  /// The paper's Fig. 6 metric: sqrt of criterion (2) at the frame / visible markers.
  std::vector<double> per_frame_error_m;
  std::vector<double> per_marker_rms_m;  ///< By model marker (NaN when never visible).
  int observations = 0;
};
FitErrors ComputeFitErrors(const kinematics::Model& model,
                           const Observations& observations,
                           const Trajectory& trajectory);

/// The per-frame marker RMS above which the adaptive loop adds wavelets when
/// FitOptions::tolerance_mm <= 0, m: derived from EstimateMarkerNoise.
double DefaultToleranceM(const Observations& observations);

/// Marker noise estimate from fourth differences of the measured paths (robust, metres per
/// coordinate), used to derive the default tolerance.
double EstimateMarkerNoise(const Observations& observations);

}  // namespace wavefit::core
