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
#include "core/fit/internal/gain_prediction.h"
#include "core/fit/internal/refinement.h"
#include "core/fit/internal/reweighting.h"
#include "core/fit/internal/robust_weights.h"

namespace wavefit::core {

namespace {

using Clock = std::chrono::steady_clock;

// A frame fitted within this factor of the per-frame IK's marker RMS has nothing left for finer
// wavelets to gain: the rest is the model's error (or noise the IK follows).
constexpr double kIkMargin = 1.1;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct RoundSolve {
  SolveSummary summary;
  Eigen::SparseMatrix<double, Eigen::RowMajor> jacobian;  // when asked for
};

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
      poor[k] = guess.per_frame_rms_m[k] > std::max(tolerance_m, kIkMargin * ik_rms[k]);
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

// The start poses the initial coefficients project: the per-frame IK's when asked for (with
// their per-frame marker RMS in `ik_rms`), `base_poses` otherwise.
bool StartPoses(const kinematics::Model& model,
                const Observations& observations,
                const FitOptions& options,
                const Eigen::MatrixXd& base_poses,
                Eigen::MatrixXd* poses,
                std::vector<double>* ik_rms,
                std::string* error) {
  *poses = base_poses;
  if (options.initial_guess != InitialGuess::kSequential) return true;
  // A good start keeps the limbs out of local minima that the rigid start (joints at zero)
  // falls into; the per-frame solves cost a small fraction of one batch iteration.
  FrameIkResult ik;
  // A robust batch fit starts from a robust per-frame IK: a plain one follows swapped labels
  // and outliers, and the solve then starts in the wrong minimum.
  FrameIkOptions frame_ik = options.frame_ik;
  if (frame_ik.loss.type == LossType::kNone) frame_ik.loss.type = options.marker_loss.type;
  if (!SolveFrameIk(model, observations, frame_ik, base_poses, &ik, error)) return false;
  *poses = std::move(ik.poses);
  *ik_rms = std::move(ik.errors.per_frame_rms_m);
  return true;
}

// The state the rounds of §3.3 carry from one to the next (basis, coefficients, weights, the
// bookkeeping of the refinement rules, the best round) and the steps of a round; FitAdaptive
// below is the loop over them.
class AdaptiveFit {
 public:
  AdaptiveFit(const kinematics::Model& model,
              const Observations& observations,
              const FitOptions& options,
              const Eigen::MatrixXd& start_poses,
              std::vector<double> ik_rms,
              FitResult* result)
      : model_(model),
        observations_(observations),
        options_(options),
        result_(result),
        adaptive_(options.method == Method::kWavelet),
        frame_s_(observations.NormalisedTimes()),
        ik_rms_(std::move(ik_rms)),
        basis_(StartBasis(options, observations.duration())),
        coefficients_(InitialCoefficients(model, basis_, frame_s_, start_poses)),
        tolerance_m_(options.refinement.tolerance_m > 0 ? options.refinement.tolerance_m
                                                        : DefaultToleranceM(observations)),
        weights_(model, observations, options, start_poses, tolerance_m_),
        stalled_(observations.num_frames(), false),
        refined_(observations.num_frames(), false),
        full_iterations_(options.solver.ceres.max_num_iterations),
        cap_(adaptive_ && options.refinement.round_iterations > 0
                 ? std::min(options.refinement.round_iterations, full_iterations_)
                 : full_iterations_),
        best_{-1, basis_, {}, {}} {
    result_->tolerance_m = tolerance_m_;
    weights_.Start(basis_, coefficients_, frame_s_, start_poses);
    if (adaptive_ && options.refinement.refine_initial_guess &&
        options.initial_guess == InitialGuess::kSequential) {
      added_ = RefineOnInitialGuess(model,
                                    weights_.judged(),
                                    frame_s_,
                                    start_poses,
                                    ik_rms_,
                                    tolerance_m_,
                                    banned_,
                                    &basis_,
                                    &coefficients_);
    }
  }

  int max_rounds() const { return adaptive_ ? options_.refinement.max_rounds : 1; }

  // Solve: eq. (5) over the current basis from the last coefficients, capped unless
  // `uncapped`. @returns false for a round stopped by the cap.
  bool Solve(bool uncapped) {
    // Only bases of the coarse B-splines and at most one wavelet level are capped: those cannot
    // fit a motion and only show where it needs resolution. Capping finer rounds too let slowly
    // converging problems (robot fits with physical terms) add every wavelet of every level.
    if (basis_.finest_level() > basis_.coarse_level() + 1) uncapped = true;
    FitOptions round_options = options_;
    round_options.solver.ceres.max_num_iterations = uncapped ? full_iterations_ : cap_;
    RoundSolve solve =
        SolveRound(model_, weights_.solved(), round_options, basis_, &parameters_, &coefficients_);
    result_->iterations += solve.summary.iterations;
    result_->solver_seconds += solve.summary.seconds;
    result_->termination = solve.summary.termination;
    result_->final_cost = solve.summary.cost;
    last_jacobian_ = std::move(solve.jacobian);
    last_solve_ = solve.summary;
    return !(!uncapped && cap_ < full_iterations_ && solve.summary.iterations >= cap_ &&
             solve.summary.termination == "NO_CONVERGENCE");
  }

  // Reweigh: the robust weights at the round's solution.
  void Reweigh() { weights_.Update(basis_, coefficients_); }

  // The round's errors over the observations the rules judge.
  FitErrors Judge() const { return ComputeFitErrors(model_, weights_.judged(), CurrentTrajectory()); }

  // The round's RoundSummary, to the result; the changes it reports are cleared.
  void Record(int round, const FitErrors& errors, double seconds) {
    RoundSummary summary;
    summary.round = round;
    summary.functions_per_level = internal::FunctionsPerLevel(basis_);
    summary.num_functions = basis_.num_active();
    summary.added = added_;
    summary.removed = removed_;
    summary.initial_cost = last_solve_.initial_cost;
    summary.cost = last_solve_.cost;
    summary.marker_rms_m = errors.marker_rms_m;
    summary.seconds = seconds;
    summary.iterations = last_solve_.iterations;
    summary.termination = last_solve_.termination;
    result_->rounds.push_back(std::move(summary));
    added_ = removed_ = 0;
  }

  // The round, with why the loop stops after it (empty: it goes on), to on_round.
  void Announce(int round, const std::string& stop) {
    result_->rounds[round].stop = stop;
    if (options_.on_round) options_.on_round(result_->rounds[round]);
  }

  // Keep the best: the converged round with the lowest marker RMS. A last round that removed
  // wavelets can end worse than the one before (the stop rule sees the loss, but the solution is
  // already gone). A round stopped by the cap is no candidate: it has not traded the marker fit
  // against the prior and the terms yet (with velocity limits, a capped first round far outside
  // them fits the markers best).
  void KeepIfBest(int round) {
    if (best_.round >= 0 &&
        !(result_->rounds[round].marker_rms_m < result_->rounds[best_.round].marker_rms_m)) {
      return;
    }
    best_.round = round;
    best_.basis = basis_;
    best_.coefficients = coefficients_;
    if (options_.compute_jacobian) best_.jacobian = last_jacobian_;
  }

  // Why the loop stops after converged round `round`, empty when it goes on.
  std::string StopReason(int round) const {
    if (round + 1 >= max_rounds()) return kStopMaxRounds;
    const std::vector<RoundSummary>& rounds = result_->rounds;
    // The last change of the active set bought less than 1 % of marker RMS.
    if (round >= 1 && rounds[round - 1].marker_rms_m - rounds[round].marker_rms_m <
                          0.01 * rounds[round - 1].marker_rms_m) {
      return kStopStable;
    }
    // The round's added functions lowered the cost by less than min_gain per doubling: what is
    // left is model error, which finer wavelets follow at several times the cost of a solve.
    const RoundSummary& r = rounds[round];
    const int before = r.num_functions - r.added + r.removed;
    if (options_.refinement.min_gain > 0 && r.added > 0 && r.initial_cost > 0 &&
        (r.initial_cost - r.cost) / r.initial_cost * before < options_.refinement.min_gain * r.added) {
      return kStopLowGain;
    }
    return "";
  }

  // Intervals refined last round that did not improve enough stay at their resolution.
  void MarkStalled(const FitErrors& errors) {
    internal::MarkStalled(errors.per_frame_rms_m,
                          previous_rms_,
                          refined_,
                          ik_rms_,
                          options_.refinement.min_improvement,
                          &stalled_);
    previous_rms_ = errors.per_frame_rms_m;
  }

  // Remove: the wavelets whose coefficients are all small, banned from then on. @returns the
  // number removed.
  int Remove() {
    const std::vector<basis::FunctionId> old_active = basis_.active();
    removed_ = RemoveSmallWavelets(options_, coefficients_, &basis_, &banned_);
    if (removed_ > 0) coefficients_ = internal::Remap(old_active, coefficients_, basis_);
    return removed_;
  }

  // Refine: the next finer wavelets centred where the fit is poor (and not stalled), starting
  // at zero. Poor is above the tolerance and, with the per-frame IK's errors at hand, above the
  // IK's error by kIkMargin: no trajectory fits a frame better than the IK, so on a real
  // capture, where model error and soft tissue keep every frame centimetres above the noise,
  // only the frames the trajectory misses by more than the model does can gain from finer
  // wavelets. (The IK's error plus the tolerance instead marked fewer frames at the noise
  // floor, where the IK fits some of the noise: the bench's fast movements ended 3.6 % worse.)
  // @returns the number added.
  int Refine(const FitErrors& errors) {
    const std::vector<basis::FunctionId> old_active = basis_.active();
    std::vector<bool> poor(observations_.num_frames());
    for (int k = 0; k < observations_.num_frames(); ++k) {
      const double floor = ik_rms_.empty() ? 0.0 : kIkMargin * ik_rms_[k];
      poor[k] = errors.per_frame_rms_m[k] > std::max(tolerance_m_, floor) && !stalled_[k];
    }
    basis::MultiresolutionBasis proposed = basis_;
    internal::AddWaveletsWherePoor(poor, banned_, frame_s_, &proposed, &refined_);
    std::vector<basis::FunctionId> candidates;
    for (const basis::FunctionId& id : proposed.active()) {
      if (id.is_wavelet && basis_.ActiveIndex(id.level, id.index) < 0) candidates.push_back(id);
    }
    added_ = 0;
    for (const basis::FunctionId& id : Paying(candidates)) added_ += basis_.AddWavelet(id.level, id.index);
    if (added_ > 0) added_ += internal::CompleteLevels(banned_, &basis_);
    if (added_ > 0) coefficients_ = internal::Remap(old_active, coefficients_, basis_);
    return added_;
  }

  // The candidates that pay: predicted to lower the cost by at least min_gain times its share
  // per active function, the stop rule's measure (StopReason) for one wavelet before the solve.
  std::vector<basis::FunctionId> Paying(const std::vector<basis::FunctionId>& candidates) const {
    if (!(options_.refinement.min_gain > 0) || candidates.empty()) return candidates;
    const Eigen::MatrixXd q = CurrentTrajectory().Evaluate(observations_.times, 0);
    const internal::WaveletGains gains =
        internal::PredictWaveletGains(model_, weights_.solved(), q, frame_s_, basis_, candidates);
    std::vector<basis::FunctionId> paying;
    for (const internal::CandidateGain& gain : gains.candidates) {
      if (gain.predicted * basis_.num_active() >= options_.refinement.min_gain * gains.cost) {
        paying.push_back(gain.id);
      }
    }
    return paying;
  }

  // The answer: the best round's solution when the last ended more than 1 % worse.
  void Finish() {
    const bool use_best = adaptive_ && result_->rounds.back().marker_rms_m >
                                           1.01 * result_->rounds[best_.round].marker_rms_m;
    result_->best_round = use_best ? best_.round : static_cast<int>(result_->rounds.size()) - 1;
    if (use_best) {
      basis_ = best_.basis;
      coefficients_ = best_.coefficients;
      result_->final_cost = result_->rounds[best_.round].cost;
      result_->termination = result_->rounds[best_.round].termination;
    }
    if (options_.compute_jacobian)
      result_->jacobian = use_best ? std::move(best_.jacobian) : std::move(last_jacobian_);
    result_->trajectory = std::make_shared<const BasisTrajectory>(CurrentTrajectory());
    result_->term_parameters = parameters_.values();
  }

 private:
  BasisTrajectory CurrentTrajectory() const {
    return BasisTrajectory(basis_,
                           coefficients_,
                           model_.dof_names(),
                           observations_.start_time(),
                           observations_.duration());
  }

  const kinematics::Model& model_;
  const Observations& observations_;
  const FitOptions& options_;
  FitResult* const result_;
  const bool adaptive_;
  const std::vector<double> frame_s_;
  const std::vector<double> ik_rms_;  // per-frame marker RMS of the sequential IK, when computed
  basis::MultiresolutionBasis basis_;
  Eigen::MatrixXd coefficients_;
  const double tolerance_m_;
  internal::Reweighting weights_;
  std::set<internal::FunctionKey> banned_;  // removed once: never re-added (no oscillation)
  std::vector<bool> stalled_, refined_;
  std::vector<double> previous_rms_;
  int added_ = 0, removed_ = 0;  // since the last round recorded
  SolveSummary last_solve_;
  residuals::TermParameters parameters_;  // the terms' own blocks, carried from round to round
  const int full_iterations_, cap_;
  Eigen::SparseMatrix<double, Eigen::RowMajor> last_jacobian_;
  struct BestRound {
    int round;
    basis::MultiresolutionBasis basis;
    Eigen::MatrixXd coefficients;
    Eigen::SparseMatrix<double, Eigen::RowMajor> jacobian;
  } best_;
};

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
  Eigen::MatrixXd poses;
  std::vector<double> ik_rms;
  if (!StartPoses(model, observations, options, base_poses, &poses, &ik_rms, error)) return false;
  AdaptiveFit fit(model, observations, options, poses, std::move(ik_rms), result);
  const int max_rounds = fit.max_rounds();
  bool uncapped = false;  // this round re-solves a capped round's basis to convergence
  for (int round = 0;; ++round) {
    const auto round_start = Clock::now();
    // The last round the limit allows is solved uncapped too: it is the answer.
    if (round + 1 >= max_rounds) uncapped = true;
    const bool converged = fit.Solve(uncapped);
    fit.Reweigh();
    const FitErrors errors = fit.Judge();
    fit.Record(round, errors, SecondsSince(round_start));
    // A round stopped by the cap only shows where resolution is missing: it adds wavelets
    // there, but the stop, stall and removal rules, which compare converged fits, wait for a
    // converged round. With nothing to add the same basis is solved again without the cap, and
    // the rules judge that solve. (The last round is never capped.)
    std::string stop;
    if (!converged) {
      uncapped = fit.Refine(errors) == 0;
    } else {
      uncapped = false;
      fit.KeepIfBest(round);
      stop = fit.StopReason(round);
      if (stop.empty()) {
        fit.MarkStalled(errors);
        const int removed = fit.Remove();
        const int added = fit.Refine(errors);
        if (added == 0 && removed == 0) stop = kStopNoChange;
      }
    }
    fit.Announce(round, stop);
    if (!stop.empty()) break;
  }
  fit.Finish();
  return true;
}

}  // namespace wavefit::core
