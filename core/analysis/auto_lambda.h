#pragma once

// The smoothing weight lambda of paper eq. (4) chosen per clip (per window of a long clip) by
// generalised cross-validation (Craven & Wahba):
//
//   V(lambda) = n RSS(lambda) / (n - tr A(lambda))^2,   tr A = tr(H(lambda)^-1 J_d^T J_d),
//
// n the scalar marker measurements, RSS the squared marker error of the fit at lambda, A the
// influence matrix of the Gauss-Newton model (core/analysis/linearized_fit.h). The grid is evaluated on
// the default fit's final basis: each lambda is one Gauss-Newton step from the default
// solution, c(lambda) = c - H(lambda)^-1 g(lambda) (one sparse LDL^T factorisation), RSS from
// forward kinematics at c(lambda), and tr A by Hutchinson's estimator with the same seeded
// Rademacher probes at every lambda (so the curve is smooth in lambda). The fit at the chosen
// lambda is that Gauss-Newton step (final_iterations = 0, its cost evaluated exactly), since a
// further Ceres iteration barely moves it. The walk's minimum is refined by the vertex of a
// parabola (one factorisation instead of two midpoints). GCV is the default (LambdaCriterion):
// it needs one factorisation per lambda and no folds. How well each choice does, measured by
// tools/bench/bench_trust.cc: tools/bench/README.md, "Can I trust this fit?".

#include <cstdint>
#include <string>
#include <vector>

#include "core/analysis/linearized_fit.h"
#include "core/fit/fit.h"
#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "core/fit/windowed_fit.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// How the walk's minimum is refined.
enum class LambdaRefinement {
  kMidpoints,  ///< The two half-steps on either side of it.
  kParabola,   ///< The vertex of the parabola through it and its neighbours.
};

/// What the grid minimises.
enum class LambdaCriterion {
  /// Generalised cross-validation (the file comment): leave-one-coordinate-out, in closed form.
  kGcv,
  /// Cross-validation over held-out spans: the observations are cut into spans of span_s of one
  /// marker, dealt to `folds` folds (seeded); for each evaluated fold the Gauss-Newton
  /// step without its observations, delta_f = -(H - A_f)^-1 (g - g_f), predicts them, and the
  /// criterion is their squared prediction error |r_f + J_f delta_f|^2 summed over the folds.
  /// It measures how well gaps are filled, which is where the prior decides.
  kHeldOutSpans,
  /// The same over interleaved single samples: each marker's visible samples are dealt in turn
  /// to the folds (every folds-th sample to one fold, the markers' phases staggered), so a held
  /// out sample has measured neighbours and its prediction error weighs noise against bias,
  /// which is the trade-off lambda sets, rather than gap filling.
  kHeldOutSamples,
};
bool ParseLambdaCriterion(const std::string& text, LambdaCriterion* criterion);
std::string LambdaCriterionName(LambdaCriterion criterion);

struct AutoLambdaOptions {
  LambdaCriterion criterion = LambdaCriterion::kGcv;
  /// Held-out criteria: the spans (samples) are dealt to `folds` folds and the first
  /// `evaluated_folds` are held out in turn (each then hides 1/folds of the data, so the reduced
  /// fits stay close to the full one at the cost of evaluated_folds factorisations per lambda).
  int folds = 10;
  int evaluated_folds = 1;
  double span_s = 0.2;  ///< kHeldOutSpans, s
  /// Range of the search, log-spaced at points_per_decade: from the fit's own lambda the search
  /// steps towards lower criterion until it rises, then evaluates the two midpoints around the
  /// minimum (full_grid: every point of the range instead of the walk). Lower weights never
  /// chose better on the bench's clips.
  double min_lambda = 3.16e-13;
  /// The default weight: picks above it were rarely better, so the search only lowers the
  /// smoothing unless asked.
  double max_lambda = 1e-11;
  int points_per_decade = 2;
  bool full_grid = false;
  LambdaRefinement refinement = LambdaRefinement::kParabola;
  /// GCV's tr A is weighed by this factor, n RSS / (n - factor tr A)^2 (1: plain GCV; above 1
  /// counters its known tendency to under-smooth).
  double trace_factor = 1.0;
  /// GCV: a weight whose Gauss-Newton step moves the joints by more than this per marker
  /// coordinate moved (RMS rad / RMS m) is not chosen (the fit's own always may be): such a step
  /// goes along directions the markers barely see, where a lower criterion at the markers says
  /// little about the joints. 3 degrees per millimetre separates the bench's bad picks from the
  /// others (tools/bench/README.md). 0: off.
  double max_joint_per_marker = 3.0 * (3.14159265358979323846 / 180.0) / 1e-3;
  int probes = 16;             ///< Hutchinson probes of tr A.
  /// The weights of the linearisation's data part (core/analysis/linearized_fit.h): the loss at
  /// its fixed scale. The fit's own (kFit), held at the default fit's, make the predictions at
  /// lower weights fit worse; kRawLoss picks alike in more time (tools/bench/README.md).
  DataWeights data_weights = DataWeights::kLossScale;
  /// Ceres iterations at the chosen lambda, started from the Gauss-Newton prediction there;
  /// 0: the prediction is the fit (its cost evaluated exactly, LinearizedFit::Cost).
  int final_iterations = 0;
  uint32_t seed = 1;

  bool IsValid(std::string* error) const;
};

/// The criterion over the grid of one window (the whole clip for one window).
struct LambdaSelection {
  double start_time = 0;  ///< s, of the window
  double end_time = 0;
  std::vector<double> lambdas;
  LambdaCriterion method = LambdaCriterion::kGcv;
  std::vector<double> criterion;        ///< V(lambda) or the held-out error, m^2
  std::vector<double> rss_m2;           ///< Squared marker error at each lambda, m^2 (GCV only).
  std::vector<double> effective_parameters;  ///< tr A at each lambda (GCV only).
  /// GCV only: the Gauss-Newton step from the fit to each lambda, RMS over the frames and the
  /// joints (not the floating base), rad, and RMS of its image at the marker coordinates, m.
  std::vector<double> joint_change_rad;
  std::vector<double> marker_change_m;
  /// Whether each weight could be chosen (AutoLambdaOptions::max_joint_per_marker).
  std::vector<bool> admissible;
  double lambda = 0;  ///< The chosen (grid minimum of V).
  /// The Gauss-Newton step's coefficients at the chosen lambda, c - H(lambda)^-1 g(lambda), in
  /// the fit's basis (rows its active functions, columns DOFs): where the exact solve starts.
  Eigen::MatrixXd predicted_coefficients;
  /// Ceres' cost at the prediction (prior at the chosen lambda); NaN when its factorisation failed.
  double predicted_cost = 0;
};

struct AutoLambdaResult {
  std::vector<LambdaSelection> windows;
  double seconds = 0;  ///< Grid and final solves (the default fit not included).
};

/// The criterion over the grid for one fit (of one window) and its minimiser.
bool SelectLambda(const kinematics::Model& model,
                  const Observations& observations,
                  const FitOptions& options,
                  const BasisTrajectory& trajectory,
                  const std::map<std::string, std::vector<double>>& term_parameters,
                  const AutoLambdaOptions& auto_options,
                  LambdaSelection* selection,
                  std::string* error);

/// From a fit made with `options` (by FitTrajectoryWindowed with `window_options`): chooses
/// lambda per window and re-solves each window at its lambda on its final basis; `result`
/// receives the new trajectory (windows blended as before), costs and iteration counts.
/// @returns false with a one-line error for a sequential fit or a failed linearisation.
bool ApplyAutoLambda(const kinematics::Model& model,
                     const Observations& observations,
                     const FitOptions& options,
                     const WindowOptions& window_options,
                     const AutoLambdaOptions& auto_options,
                     FitResult* result,
                     AutoLambdaResult* selection,
                     std::string* error);

}  // namespace wavefit::core
