#pragma once

// What a fit returns, whichever method made it: the trajectory and how each solve went. Apart
// from the dispatcher (core/fit/fit.h) so that the methods it dispatches to can return it.

#include <Eigen/SparseCore>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/fit/trajectory.h"

namespace wavefit::core {

struct RoundSummary {
  int round = 0;
  /// Active functions per level: [0] the coarse B-splines, [1 + j - L] wavelets of level j.
  /// Sequential: one entry, the frames.
  std::vector<int> functions_per_level;
  int num_functions = 0;
  int added = 0;    ///< Wavelets added before this round's solve.
  int removed = 0;  ///< Wavelets removed before this round's solve.
  /// Ceres' cost at the start of the round's solve: the last round's solution with the new
  /// wavelets at zero (under this round's weights).
  double initial_cost = 0;
  double cost = 0;  ///< Ceres' final cost (1/2 sum of squares, incl. the prior).
  /// With a reweighted robust loss, over the observations it counts as inliers (what the
  /// refinement, stop and best-round rules judge); else over every observation.
  double marker_rms_m = 0;
  double seconds = 0;
  int iterations = 0;
  std::string termination;
  /// Why the adaptive loop stopped after this round (one of the kStop* codes below); empty for
  /// every round but the last.
  std::string stop;
};

/// The reached RefinementOptions::max_rounds.
inline constexpr char kStopMaxRounds[] = "max_rounds";
/// The round's marker RMS is within 1 % of the last converged round's.
inline constexpr char kStopStable[] = "stable";
/// No wavelet to add (no frame poor, or none left there) and none to remove.
inline constexpr char kStopNoChange[] = "no_change";
/// The round's cost reduction per added function is under RefinementOptions::min_gain.
inline constexpr char kStopLowGain[] = "low_gain";

struct FitResult {
  std::shared_ptr<const Trajectory> trajectory;
  std::vector<RoundSummary> rounds;
  /// The round whose solution is the result: the last, unless a later round ended more than
  /// 1 % worse in marker RMS than an earlier one (then the best).
  int best_round = 0;
  int iterations = 0;         ///< Ceres iterations over all solves.
  double solver_seconds = 0;  ///< Time inside Ceres.
  double total_seconds = 0;
  std::string termination;  ///< Of the last solve.
  double final_cost = 0;
  double tolerance_m = 0;  ///< The tolerance the adaptive loop used.
  /// Frames where some DOF had no visible marker depending on it (or fewer than 3 markers were
  /// visible): there the prior (batch) or interpolation (sequential) decided the pose.
  std::vector<int> underdetermined_frames;
  /// With FitOptions::compute_jacobian: Ceres' Jacobian at the batch solution (marker rows,
  /// then the prior's and the terms'), empty otherwise.
  Eigen::SparseMatrix<double, Eigen::RowMajor> jacobian;
  /// The final values of the terms' own parameter blocks (residuals::TermParameters), by name.
  std::map<std::string, std::vector<double>> term_parameters;
};

}  // namespace wavefit::core
