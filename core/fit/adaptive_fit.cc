#include "core/fit/adaptive_fit.h"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <set>

#include "basis/lifting.h"
#include "core/fit/basis_problem.h"
#include "core/fit/fit_errors.h"
#include "core/fit/frame_ik.h"
#include "core/fit/initial_guess.h"
#include "core/fit/internal/refinement.h"
#include "core/fit/internal/robust_weights.h"

namespace wavefit::core {

namespace {

using Clock = std::chrono::steady_clock;

// Observations whose robust weight falls below this (Cauchy: residual over 3 times the scale)
// count as outliers for the refinement rules.
constexpr double kInlierWeight = 0.1;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct RoundSolve {
  SolveSummary summary;
  Eigen::SparseMatrix<double, Eigen::RowMajor> jacobian;  // when asked for
};

// The level of the projection that gives the robust weights their start (before the level shift of
// long clips): 11 B-splines over 5 s, too coarse to follow a label swap of 0.2 s or more.
constexpr int kWeightLevel = 3;

// One round: eq. (5) over the current basis from `coefficients`, which receive the solution.
RoundSolve SolveRound(const kinematics::Model& model,
                      const Observations& observations,
                      const FitOptions& options,
                      const basis::MultiresolutionBasis& basis,
                      residuals::TermParameters* parameters,
                      Eigen::MatrixXd* coefficients) {
  BasisProblemOptions problem_options;
  problem_options.block_layout = options.solver.block_layout;
  problem_options.compress_frames = options.solver.compress_frames;
  // Reweighted observations carry the robust loss themselves.
  if (!internal::AppliesLossByReweighting(options)) problem_options.marker_loss = options.marker_loss;
  // The Jacobian is asked for to show the paper's wavelet structure (Fig. 3-4), which lifting
  // would replace by B-splines and grouping would reorder.
  problem_options.lift_complete_levels =
      options.basis.lift_complete_levels && !options.compute_jacobian;
  problem_options.group_frames = !options.compute_jacobian;
  problem_options.num_threads = options.solver.num_threads;
  BasisProblem problem(model, observations, basis, *coefficients, problem_options, parameters);
  problem.AddObservations();
  problem.AddSmoothnessPrior(options.prior.order, options.prior.lambda);
  // A weak velocity prior on top: polynomials of degree < m cost nothing under the m-th
  // derivative, so without it a limb occluded at the end of a clip could drift off
  // quadratically; with it, such a limb holds its last pose.
  problem.AddSmoothnessPrior(1, options.prior.velocity_lambda);
  for (const auto& term : options.terms) problem.AddTerm(*term);
  RoundSolve solve;
  problem.Solve(options.solver.ceres, &solve.summary);
  *coefficients = problem.coefficients();
  if (options.compute_jacobian) solve.jacobian = problem.Jacobian();
  return solve;
}

// The first refinements, on the projected initial guess instead of solutions, without a Ceres
// solve per level: a frame is refined while the projection fits its markers worse than the
// tolerance and than the per-frame IK it projects (by 10 %), so the solve starts at about the
// resolution the motion needs. (The stall rule of the solve rounds does not apply here: a level
// too coarse for a periodic motion, e.g. a running stride, gains nothing until a finer one
// resolves it.) @returns the wavelets added.
int RefineOnInitialGuess(const kinematics::Model& model,
                         const Observations& observations,
                         const std::vector<double>& frame_s,
                         const Eigen::MatrixXd& poses,
                         const std::vector<double>& ik_rms,
                         double tolerance_m,
                         const std::set<internal::FunctionKey>& banned,
                         basis::MultiresolutionBasis* basis,
                         Eigen::MatrixXd* coefficients) {
  int added = 0;
  std::vector<bool> poor(observations.num_frames()), refined;
  for (;;) {
    const BasisTrajectory guess_trajectory(*basis,
                                           *coefficients,
                                           model.dof_names(),
                                           observations.start_time(),
                                           observations.duration());
    const FitErrors guess = ComputeFitErrors(model, observations, guess_trajectory);
    VLOG(1) << "initial guess on " << basis->num_active() << " functions: marker RMS "
            << guess.marker_rms_m * 1e3 << " mm";
    for (int k = 0; k < observations.num_frames(); ++k) {
      poor[k] = guess.per_frame_rms_m[k] > std::max(tolerance_m, 1.1 * ik_rms[k]);
    }
    const int round_added = internal::AddWaveletsWherePoor(poor, banned, frame_s, basis, &refined);
    if (round_added == 0) return added;
    added += round_added;
    *coefficients = InitialCoefficients(model, *basis, frame_s, poses);
  }
}

// Removes the wavelets whose coefficients are all below the threshold (§3.3), banning them.
// Removal saves solver work, but the complete levels the solve lifts to B-splines cost nothing
// extra per frame, and removing one of their wavelets would make the next solve pay for every
// wavelet of them: they are kept. @returns the number removed.
int RemoveSmallWavelets(const FitOptions& options,
                        const Eigen::MatrixXd& coefficients,
                        basis::MultiresolutionBasis* basis,
                        std::set<internal::FunctionKey>* banned) {
  const std::vector<basis::FunctionId> active = basis->active();
  const int keep_below = options.basis.lift_complete_levels ? basis::LiftedBasis(*basis).level()
                                                            : basis->coarse_level();
  int removed = 0;
  for (size_t a = 0; a < active.size(); ++a) {
    const auto& id = active[a];
    if (!id.is_wavelet || id.level < keep_below) continue;
    if (coefficients.row(a).cwiseAbs().maxCoeff() < options.refinement.coefficient_threshold) {
      basis->RemoveWavelet(id.level, id.index);
      banned->insert(internal::KeyOf(id));
      ++removed;
    }
  }
  return removed;
}

}  // namespace

basis::MultiresolutionBasis StartBasis(const FitOptions& options, double duration) {
  const BasisOptions& b = options.basis;
  if (options.method != Method::kWavelet) {
    return basis::MultiresolutionBasis(b.degree, b.bspline_level, b.bspline_level);
  }
  // The levels are set for clips (windows) of up to 5 s. A longer one gets as many more levels
  // as it has doublings of 5 s, so that its coarse knots stay as far apart in seconds: a coarse
  // basis far coarser than the motion leads the first solve into wrong minima (a 20 s clip at
  // coarse level 3 ended 111 deg off in joint angles, at coarse level 5 within 0.4).
  const int shift = internal::LevelShift(duration);
  const int top = std::min(b.max_level + shift, 14);
  if (b.coarse_level == BasisOptions::kCoarseLevelFromDuration) {
    return basis::MultiresolutionBasis(b.degree, std::min(internal::LevelForKnotSpacing(duration), top), top);
  }
  return basis::MultiresolutionBasis(b.degree, std::min(b.coarse_level + shift, 12), top);
}

bool FitAdaptive(const kinematics::Model& model,
                 const Observations& observations,
                 const FitOptions& options,
                 const Eigen::MatrixXd& base_poses,
                 FitResult* result,
                 std::string* error) {
  const std::vector<double> frame_s = observations.NormalisedTimes();
  const bool adaptive = options.method == Method::kWavelet;
  basis::MultiresolutionBasis basis = StartBasis(options, observations.duration());
  Eigen::MatrixXd poses = base_poses;
  std::vector<double> ik_rms;  // per-frame marker RMS of the sequential IK, when computed
  if (options.initial_guess == InitialGuess::kSequential) {
    // A good start keeps the limbs out of local minima that the rigid start (joints at zero)
    // falls into; the per-frame solves cost a small fraction of one batch iteration.
    FrameIkResult ik;
    // A robust batch fit starts from a robust per-frame IK: a plain one follows swapped labels
    // and outliers, and the solve then starts in the wrong minimum.
    FrameIkOptions frame_ik = options.frame_ik;
    if (frame_ik.loss.type == LossType::kNone) frame_ik.loss.type = options.marker_loss.type;
    if (!SolveFrameIk(model, observations, frame_ik, base_poses, &ik, error)) return false;
    poses = std::move(ik.poses);
    ik_rms = std::move(ik.errors.per_frame_rms_m);
  }
  Eigen::MatrixXd coefficients = InitialCoefficients(model, basis, frame_s, poses);
  result->tolerance_m = options.refinement.tolerance_m > 0 ? options.refinement.tolerance_m
                                                           : DefaultToleranceM(observations);
  auto to_trajectory = [&](const Eigen::MatrixXd& c) {
    return BasisTrajectory(
        basis, c, model.dof_names(), observations.start_time(), observations.duration());
  };
  // With a reweighted robust loss the solves see `weighted`, and the refinement, stall, stop
  // and best-round rules judge `inliers`: the observations the loss has not discounted.
  const bool reweight = internal::AppliesLossByReweighting(options);
  const double noise_m = reweight ? EstimateMarkerNoise(observations) : 0;
  Observations weighted, inliers;
  // In a frame the fit does not resolve yet (its median residual above the tolerance: a coarse
  // early round misses fast movements by far more than the noise), a sample counts as an
  // outlier only where the per-frame IK, robust itself and free of the basis' resolution,
  // disagrees with it too. Where the fit resolves the frame, its own residuals decide, which
  // also catches labels swapped for long enough that the per-frame IK followed them.
  std::vector<double> ik_weights;
  if (reweight) {
    ik_weights = internal::RobustWeights(model, observations, internal::ResidualNorms(model, observations, poses),
                                         options.marker_loss, noise_m);
  }
  auto reweigh = [&]() {
    if (!reweight) return;
    const Eigen::MatrixXd q = to_trajectory(coefficients).Evaluate(observations.times, 0);
    const std::vector<double> norms = internal::ResidualNorms(model, observations, q);
    std::vector<double> weights = internal::RobustWeights(model, observations, norms, options.marker_loss, noise_m);
    std::vector<double> frame;
    for (int k = 0; k < observations.num_frames(); ++k) {
      const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
      if (begin == end) continue;
      frame.assign(norms.begin() + begin, norms.begin() + end);
      std::nth_element(frame.begin(), frame.begin() + frame.size() / 2, frame.end());
      if (frame[frame.size() / 2] <= result->tolerance_m) continue;
      for (int i = begin; i < end; ++i) weights[i] = std::max(weights[i], ik_weights[i]);
    }
    internal::ApplyWeights(observations, weights, kInlierWeight, &weighted, &inliers);
  };
  reweigh();
  // The start basis follows a motion to within 0.08 s, and so it can follow labels swapped for
  // half a second too, with the weights from the per-frame IK alone (robust, but a swap between
  // markers of one body still bends it). The first weights come instead from the IK's poses
  // projected onto the coarsest level, which cannot follow such a swap: there the swapped samples
  // stand out. Where that basis misses fast movements, the frames are unresolved and the IK's
  // weights hold (see reweigh). A Ceres solve at that level would not change the weights much:
  // from the projection its Gauss-Newton steps overshoot, and most of a capped solve's
  // iterations were rejected steps.
  const int weight_level = std::min(kWeightLevel + internal::LevelShift(observations.duration()),
                                    basis.coarse_level());
  if (reweight && adaptive && weight_level < basis.coarse_level()) {
    const basis::MultiresolutionBasis fine = basis;
    const Eigen::MatrixXd fine_coefficients = coefficients;
    basis = basis::MultiresolutionBasis(options.basis.degree, weight_level, weight_level);
    coefficients = InitialCoefficients(model, basis, frame_s, poses);
    reweigh();
    basis = fine;
    coefficients = fine_coefficients;
  }
  const Observations& solved = reweight ? weighted : observations;
  const Observations& judged = reweight ? inliers : observations;

  std::set<internal::FunctionKey> banned;  // removed once: never re-added (no oscillation)
  std::vector<bool> stalled(observations.num_frames(), false);
  std::vector<bool> refined(observations.num_frames(), false);
  std::vector<double> previous_rms;
  int added = 0, removed = 0;
  if (adaptive && options.refinement.refine_initial_guess &&
      options.initial_guess == InitialGuess::kSequential) {
    added = RefineOnInitialGuess(model,
                                 judged,
                                 frame_s,
                                 poses,
                                 ik_rms,
                                 result->tolerance_m,
                                 banned,
                                 &basis,
                                 &coefficients);
  }
  residuals::TermParameters parameters;  // the terms' own blocks, carried from round to round
  // The converged round with the lowest marker RMS: a last round that removed wavelets can end
  // worse than the one before (the stop rule sees the loss, but the solution is already gone). A
  // round stopped by the cap is no candidate: it has not traded the marker fit against the prior
  // and the terms yet (with velocity limits, a capped first round far outside them fits the
  // markers best).
  int best_round = -1;
  basis::MultiresolutionBasis best_basis = basis;
  Eigen::MatrixXd best_coefficients;
  Eigen::SparseMatrix<double, Eigen::RowMajor> best_jacobian, last_jacobian;
  const int max_rounds = adaptive ? options.refinement.max_rounds : 1;
  const int full_iterations = options.solver.ceres.max_num_iterations;
  const int cap = adaptive && options.refinement.round_iterations > 0
                      ? std::min(options.refinement.round_iterations, full_iterations)
                      : full_iterations;
  FitOptions round_options = options;
  bool uncapped = false;  // this round re-solves a capped round's basis to convergence
  for (int round = 0;; ++round) {
    const auto round_start = Clock::now();
    // The last round the limit allows is solved uncapped too: it is the answer.
    if (round + 1 >= max_rounds) uncapped = true;
    // Only bases of the coarse B-splines and at most one wavelet level are capped: those cannot
    // fit a motion and only show where it needs resolution. Capping finer rounds too let slowly
    // converging problems (robot fits with physical terms) add every wavelet of every level.
    if (basis.finest_level() > basis.coarse_level() + 1) uncapped = true;
    round_options.solver.ceres.max_num_iterations = uncapped ? full_iterations : cap;
    RoundSolve solve = SolveRound(model, solved, round_options, basis, &parameters, &coefficients);
    const bool unconverged = !uncapped && cap < full_iterations && solve.summary.iterations >= cap &&
                             solve.summary.termination == "NO_CONVERGENCE";
    result->iterations += solve.summary.iterations;
    result->solver_seconds += solve.summary.seconds;
    result->termination = solve.summary.termination;
    result->final_cost = solve.summary.cost;
    last_jacobian = std::move(solve.jacobian);
    reweigh();
    const FitErrors errors = ComputeFitErrors(model, judged, to_trajectory(coefficients));
    RoundSummary summary;
    summary.round = round;
    summary.functions_per_level = internal::FunctionsPerLevel(basis);
    summary.num_functions = basis.num_active();
    summary.added = added;
    summary.removed = removed;
    summary.cost = solve.summary.cost;
    summary.marker_rms_m = errors.marker_rms_m;
    summary.seconds = SecondsSince(round_start);
    summary.iterations = solve.summary.iterations;
    summary.termination = solve.summary.termination;
    if (options.on_round) options.on_round(summary);
    result->rounds.push_back(std::move(summary));
    if (!unconverged &&
        (best_round < 0 || errors.marker_rms_m < result->rounds[best_round].marker_rms_m)) {
      best_round = round;
      best_basis = basis;
      best_coefficients = coefficients;
      if (options.compute_jacobian) best_jacobian = last_jacobian;
    }
    // A round stopped by the cap only shows where resolution is missing: it adds wavelets
    // there, but the stop, stall and removal rules, which compare converged fits, wait for a
    // converged round. With nothing to add, or at the round limit, the same basis is solved
    // again without the cap, and the rules judge that solve.
    uncapped = false;
    if (unconverged) {
      added = removed = 0;
      if (round + 1 < max_rounds) {
        const std::vector<basis::FunctionId> old_active = basis.active();
        std::vector<bool> poor(observations.num_frames());
        for (int k = 0; k < observations.num_frames(); ++k) {
          poor[k] = errors.per_frame_rms_m[k] > result->tolerance_m && !stalled[k];
        }
        added = internal::AddWaveletsWherePoor(poor, banned, frame_s, &basis, &refined);
        if (added > 0) {
          coefficients = internal::Remap(old_active, coefficients, basis);
          continue;
        }
      }
      uncapped = true;
      continue;
    }
    if (round + 1 >= max_rounds) break;
    // Stable: the last change of the active set bought less than 1 % of marker RMS.
    if (round >= 1 && result->rounds[round - 1].marker_rms_m - errors.marker_rms_m <
                          0.01 * result->rounds[round - 1].marker_rms_m) {
      break;
    }
    // Intervals refined last round that did not improve enough stay at their resolution.
    internal::MarkStalled(errors.per_frame_rms_m,
                          previous_rms,
                          refined,
                          ik_rms,
                          options.refinement.min_improvement,
                          &stalled);
    previous_rms = errors.per_frame_rms_m;

    const std::vector<basis::FunctionId> old_active = basis.active();
    removed = RemoveSmallWavelets(options, coefficients, &basis, &banned);
    // Add the next finer wavelets centred where the fit is poor.
    std::vector<bool> poor(observations.num_frames());
    for (int k = 0; k < observations.num_frames(); ++k) {
      poor[k] = errors.per_frame_rms_m[k] > result->tolerance_m && !stalled[k];
    }
    added = internal::AddWaveletsWherePoor(poor, banned, frame_s, &basis, &refined);
    if (added == 0 && removed == 0) break;
    coefficients = internal::Remap(old_active, coefficients, basis);
  }
  // The best round's solution when the last ended more than 1 % worse.
  const bool use_best = adaptive && result->rounds.back().marker_rms_m >
                                        1.01 * result->rounds[best_round].marker_rms_m;
  result->best_round = use_best ? best_round : static_cast<int>(result->rounds.size()) - 1;
  if (use_best) {
    basis = best_basis;
    coefficients = best_coefficients;
    result->final_cost = result->rounds[best_round].cost;
    result->termination = result->rounds[best_round].termination;
  }
  if (options.compute_jacobian)
    result->jacobian = use_best ? std::move(best_jacobian) : std::move(last_jacobian);
  result->trajectory = std::make_shared<const BasisTrajectory>(to_trajectory(coefficients));
  result->term_parameters = parameters.values();
  return true;
}

}  // namespace wavefit::core
