#pragma once

// What a fit is asked to do, as nested option structs with in-class defaults. Each struct has
// IsValid, whose error names the offending field ("coarse_level must be 0..12, got 13");
// FitOptions::IsValid prefixes the struct's field ("basis.coarse_level ..."), so a caller that
// maps its own names onto fields (the command line) can translate the message.

#include <ceres/loss_function.h>
#include <ceres/solver.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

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
  kChain,     ///< One block per basis function and kinematic chain (the default).
  kDof,       ///< One block per basis function and DOF.
};
bool ParseBlockLayout(const std::string& text, BlockLayout* layout);
std::string BlockLayoutName(BlockLayout layout);

/// The DOF partition of a layout for `model`.
std::vector<std::vector<int>> LayoutChains(const kinematics::Model& model, BlockLayout layout);

/// Where the batch solve starts.
enum class InitialGuess {
  kRigid,       ///< The paper's: base from a rigid fit of the root markers, joints at zero.
  kSequential,  ///< The sequential IK (with limb restarts) projected onto the basis.
};
bool ParseInitialGuess(const std::string& text, InitialGuess* guess);
std::string InitialGuessName(InitialGuess guess);

/// A robust loss on each marker residual (Ceres' HuberLoss / CauchyLoss), or none.
enum class LossType { kNone, kHuber, kCauchy };
bool ParseLossType(const std::string& text, LossType* type);
std::string LossTypeName(LossType type);

struct RobustLossOptions {
  LossType type = LossType::kNone;
  double scale_m = 0.02;  ///< Residual norm where the loss turns robust, m (see `reweight`).
  /// Batch fits: apply the loss by reweighting the compressed frames between rounds
  /// (core/fit/internal/robust_weights.h), at the compressed fit's speed and with a scale per marker
  /// from the capture's noise and the marker's residuals (scale_m then holds for the per-frame
  /// IK only); false: Ceres' loss on one residual per observation, scale scale_m.
  bool reweight = true;

  bool IsValid(std::string* error) const;
};

/// A new loss for AddResidualBlock (the problem takes ownership), nullptr for LossType::kNone.
ceres::LossFunction* MakeLossFunction(const RobustLossOptions& options);

/// The multiresolution basis.
struct BasisOptions {
  static constexpr int kCoarseLevelFromDuration = -1;

  int degree = 3;  ///< B-spline degree of the basis (1..5).
  /// L: V^L holds the coarse B-splines (11 cubic at L = 3), for a clip of up to 5 s; a longer
  /// clip (one window of it) uses L + ceil(log2(duration / 5 s)), so that the coarse knots stay
  /// about as far apart in seconds (capped at 12). kCoarseLevelFromDuration (the default): the
  /// coarsest level whose knots are at most 0.08 s apart over the clip (window): 6 for 5 s, 4 for
  /// 1 s, 7 for 10 s. The loop then only adds wavelets where the motion is faster than that. A
  /// coarser start costs more, not less: a frame touches degree + 1 B-splines of any level but
  /// about 7 more functions per partly active wavelet level, and the early rounds drive bases
  /// that cannot fit the motion (tools/bench/README.md, Speed).
  int coarse_level = kCoarseLevelFromDuration;
  /// K: wavelets of levels L <= j < K may be added (span V^K); for a clip of up to 5 s, shifted
  /// like L (capped at 14); at least L, or 6 with the level from the duration.
  int max_level = 8;
  int bspline_level = 5;  ///< Level of the fixed basis of Method::kBSpline.
  /// Solve each round in an equivalent basis: when every wavelet of levels L..J-1 is active,
  /// the coarse B-splines and those wavelets span V^J exactly, so they are replaced by the
  /// 2^J + m B-splines of V^J (local support: a frame touches m + 1 of them instead of the
  /// m + 1 + (all overlapping wavelets)), and converted back after the solve. Same subspace,
  /// same minimum; far fewer nonzeros in J^T J. Off when the Jacobian is asked for (which then
  /// shows the paper's wavelet structure).
  bool lift_complete_levels = true;

  bool IsValid(std::string* error) const;
};

/// The smoothness prior of paper eq. (4), in physical time.
struct PriorOptions {
  /// lambda/2 * rate * int |d^m q/dt^m|^2 dt, i.e. per frame, so one value smooths clips of
  /// any length and rate alike.
  double lambda = 1e-11;
  int order = 3;  ///< m: 2 (acceleration) or 3 (jerk); at most the basis degree.
  /// Weight of a weak first-derivative prior, velocity_lambda/2 * rate * int |dq/dt|^2 dt, that
  /// keeps joints with no data at the end of a clip from drifting (0: none).
  double velocity_lambda = 1e-8;

  bool IsValid(std::string* error) const;
};

/// The adaptive loop of Method::kWavelet (paper §3.3).
struct RefinementOptions {
  /// Wavelets whose scaled coefficients are all below this (rad or m) are removed.
  double coefficient_threshold = 1e-3;
  /// Per-frame marker RMS above which wavelets are added, m; <= 0: derived from the data's
  /// noise (DefaultToleranceM).
  double tolerance_m = 0;
  /// An interval refined in the last round whose error fell by less than this fraction is not
  /// refined again: the remaining error is model error, not missing resolution (paper §4).
  double min_improvement = 0.1;
  int max_rounds = 12;
  /// What a wavelet must buy to be added, and a round to go on: a candidate is added when its
  /// predicted cost reduction (core/fit/internal/gain_prediction.h) is at least this fraction of
  /// the cost of the frames it spans, and the loop stops when a round lowered the cost by less
  /// than this fraction per doubling of the functions ((dC / C) / (added / functions before)).
  /// On real captures model error keeps the cost far above the noise, and finer wavelets buy a
  /// few per cent of it at several times the solve's cost. 0: the paper's rule (every poor frame
  /// is refined, until a round gains less than 1 %).
  double min_gain = 0.05;
  /// Ceres iterations of a round's solve on the coarse B-splines alone or with one wavelet level;
  /// 0: no cap. Such rounds only have to show where resolution is missing, and a basis too
  /// coarse for the motion converges slowly to a fit that is discarded anyway. A round stopped by
  /// the cap only adds wavelets where the fit is poor; the stop, stall and removal rules judge
  /// converged solves alone, so when a capped round adds nothing (or the round limit is
  /// reached) its basis is solved again uncapped.
  int round_iterations = 8;
  /// With the sequential initial guess: before the first solve, refine the basis on the
  /// projected guess (a frame while the projection fits worse than the tolerance and than the
  /// per-frame IK by 10 %), re-projecting instead of solving. Far fewer Ceres iterations on clean
  /// captures, but the solve then starts from the IK's own glitches, which heavy occlusion makes
  /// much worse (tools/bench/README.md, Speed): off by default.
  bool refine_initial_guess = false;

  bool IsValid(std::string* error) const;
};

/// Per-frame inverse kinematics (criterion (2) at one frame), core/fit/frame_ik.h.
struct FrameIkOptions {
  FrameIkOptions();

  /// Random restarts of each limb chain (first frame, and frames whose error jumps), against
  /// local minima far from the start.
  int restarts = 8;
  uint32_t seed = 1;
  RobustLossOptions loss;
  /// Ceres settings of each frame's solve (a small dense problem: dense normal Cholesky).
  ceres::Solver::Options solver;

  bool IsValid(std::string* error) const;
};

/// The batch solve: Ceres' sparse trust region over the coefficients.
struct SolverOptions {
  SolverOptions();

  /// Ceres settings of every solve (trust region, linear solver, tolerances, iterations).
  ceres::Solver::Options ceres;
  /// Threads: of a windowed fit's windows, or within one window of its per-frame kinematics and
  /// compression (Ceres itself on one, so that no output depends on the count).
  int num_threads = 1;
  BlockLayout block_layout = BlockLayout::kChain;
  /// Give Ceres each frame's markers compressed to one residual per chain (FrameResidual: the
  /// same cost, gradient and Gauss-Newton matrix, fewer rows) instead of one per observation.
  /// Needs the chain layout and no robust loss; otherwise MarkerResidual is used.
  bool compress_frames = true;

  bool IsValid(std::string* error) const;
};

struct RoundSummary;

struct FitOptions {
  Method method = Method::kWavelet;
  InitialGuess initial_guess = InitialGuess::kSequential;
  BasisOptions basis;
  PriorOptions prior;
  RefinementOptions refinement;
  /// The per-frame IK of Method::kSequential and of the sequential initial guess.
  FrameIkOptions frame_ik;
  SolverOptions solver;
  /// On each marker residual of the batch solve.
  /// Robust by default: with the reweighting, outliers and swapped labels cost the clean
  /// capture little (tools/bench/README.md, Robust fits). The per-frame IK has its own loss
  /// (frame_ik.loss, none by default).
  RobustLossOptions marker_loss = RobustLossOptions{LossType::kCauchy};
  /// Residual terms beyond the markers and the prior (joint soft limits, ...), added to every
  /// solve (each round, each window).
  std::vector<std::shared_ptr<const residuals::ResidualTerm>> terms;
  /// Batch methods: FitResult::jacobian receives Ceres' Jacobian at the solution.
  bool compute_jacobian = false;
  /// Called after every round of the adaptive loop (and the single solve of the others).
  std::function<void(const RoundSummary&)> on_round;
  /// The floating base's rotation vectors are unwrapped (|r| may exceed pi) starting from the
  /// equivalent nearest this; the windowed fit passes the previous window's value so that
  /// neighbouring windows agree on the branch.
  Eigen::Vector3d base_rotation_reference = Eigen::Vector3d::Zero();

  /// Errors name the field with its struct: "basis.coarse_level must be 0..12, got 13".
  bool IsValid(std::string* error) const;
};

}  // namespace wavefit::core
