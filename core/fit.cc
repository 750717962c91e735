#include "core/fit.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <map>
#include <set>
#include <random>
#include <tuple>

#include "basis/lifting.h"
#include "core/initial_guess.h"
#include "kinematics/forward_kinematics.h"
#include "residuals/coefficient_layout.h"
#include "residuals/frame_kinematics.h"
#include "residuals/frame_residual.h"
#include "residuals/marker_residual.h"
#include "residuals/smoothness_prior.h"

namespace wavefit::core {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

ceres::LossFunction* MakeLoss(const FitOptions& options) {
  const double scale = options.robust_scale_mm * 1e-3;
  if (options.robust_loss == "huber") return new ceres::HuberLoss(scale);
  if (options.robust_loss == "cauchy") return new ceres::CauchyLoss(scale);
  return nullptr;
}

struct SolveOutput {
  double cost = 0;
  int iterations = 0;
  double seconds = 0;
  std::string termination;
  ceres::CRSMatrix jacobian;  // at the solution, when asked for
};

// Ceres' Jacobian (marker rows, then prior and plug-in rows) at the current point as text:
// a "# rows cols nonzeros" line, then one "row col value" line per stored entry (the CRS matrix
// in triplets; columns ordered as Ceres orders the parameter blocks).
std::string JacobianText(const ceres::CRSMatrix& jacobian) {
  std::string text = "# " + std::to_string(jacobian.num_rows) + " " + std::to_string(jacobian.num_cols) + " " +
                     std::to_string(jacobian.values.size()) + "\n";
  char line[96];
  for (int row = 0; row < jacobian.num_rows; ++row) {
    for (int i = jacobian.rows[row]; i < jacobian.rows[row + 1]; ++i) {
      std::snprintf(line, sizeof(line), "%d %d %.6g\n", row, jacobian.cols[i], jacobian.values[i]);
      text += line;
    }
  }
  return text;
}

// One Ceres solve of eq. (5) over the coefficients of a fixed basis, warm-started from
// `coefficients` (active functions x DOFs), which receives the solution.
SolveOutput SolveInBasis(const kinematics::Model& model,
                         const Observations& observations,
                         const std::vector<double>& frame_s,
                         const basis::MultiresolutionBasis& basis,
                         const FitOptions& options,
                         Eigen::MatrixXd* coefficients);

// SolveInBasis, in the equivalent lifted basis (basis/lifting.h) when
// FitOptions::lift_complete_levels is set and some wavelet level is complete.
SolveOutput SolveFixedBasis(const kinematics::Model& model,
                            const Observations& observations,
                            const std::vector<double>& frame_s,
                            const basis::MultiresolutionBasis& basis,
                            const FitOptions& options,
                            Eigen::MatrixXd* coefficients) {
  if (!options.lift_complete_levels || !options.dump_jacobian.empty()) {
    return SolveInBasis(model, observations, frame_s, basis, options, coefficients);
  }
  const basis::LiftedBasis lifted(basis);
  if (!lifted.lifts()) return SolveInBasis(model, observations, frame_s, basis, options, coefficients);
  Eigen::MatrixXd lifted_coefficients = lifted.ToLifted(*coefficients);
  const SolveOutput output =
      SolveInBasis(model, observations, frame_s, lifted.basis(), options, &lifted_coefficients);
  *coefficients = lifted.FromLifted(lifted_coefficients);
  return output;
}

SolveOutput SolveInBasis(const kinematics::Model& model,
                         const Observations& observations,
                         const std::vector<double>& frame_s,
                         const basis::MultiresolutionBasis& basis,
                         const FitOptions& options,
                         Eigen::MatrixXd* coefficients) {
  residuals::CoefficientLayout layout(basis.num_active(), LayoutChains(model, options.block_layout));
  layout.FromMatrix(*coefficients);
  std::vector<residuals::FrameBasis> frames(observations.num_frames());
  for (int k = 0; k < observations.num_frames(); ++k) {
    basis.EvaluateNonzero(frame_s[k], 0, &frames[k].functions, &frames[k].values);
  }
  residuals::FrameKinematics cache(&model, &layout, std::move(frames), options.num_threads);

  // Per-frame compression gives Ceres the same Gauss-Newton model from far fewer rows; a robust
  // loss needs the individual marker residuals.
  const bool compress = options.compress_frames && options.robust_loss == "none" &&
                        options.block_layout == BlockLayout::kChain;
  std::unique_ptr<residuals::FrameCompression> compression;
  if (compress) {
    std::vector<std::vector<residuals::FrameObservation>> per_frame(observations.num_frames());
    for (const Observation& o : observations.list) per_frame[o.frame].push_back({o.marker, o.y_W});
    compression = std::make_unique<residuals::FrameCompression>(&cache, std::move(per_frame));
  }
  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback =
      compress ? static_cast<ceres::EvaluationCallback*>(compression.get()) : &cache;
  ceres::Problem problem(problem_options);
  ceres::LossFunction* loss = MakeLoss(options);
  std::vector<double*> blocks;
  if (compress) {
    std::vector<int> chain_of_dof(model.num_dofs());
    for (int c = 0; c < layout.num_chains(); ++c) {
      for (int dof : layout.chain_dofs(c)) chain_of_dof[dof] = c;
    }
    for (int k = 0; k < observations.num_frames(); ++k) {
      const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
      if (begin == end) continue;
      // The chains some visible marker of this frame depends on; the others carry no data.
      std::vector<bool> seen(layout.num_chains(), false);
      seen[0] = true;
      for (int i = begin; i < end; ++i) {
        for (int dof : model.marker_dofs(observations.list[i].marker)) seen[chain_of_dof[dof]] = true;
      }
      for (int c = 0; c < layout.num_chains(); ++c) {
        if (!seen[c]) continue;
        auto cost = residuals::FrameResidual::Create(compression.get(), &layout, k, c, &blocks);
        problem.AddResidualBlock(cost.release(), nullptr, blocks);
      }
    }
  } else {
    for (const Observation& o : observations.list) {
      auto cost = residuals::MarkerResidual::Create(&cache, &layout, o.frame, o.marker, o.y_W, &blocks);
      problem.AddResidualBlock(cost.release(), loss, blocks);
    }
  }
  // Prior: lambda/2 rate int |q^(m)(t)|^2 dt = lambda/2 rate T^(1-2m) int |f^(m)(s)|^2 ds.
  const int m = options.smooth_order;
  const double lambda_s =
      options.lambda * observations.rate * std::pow(observations.duration(), 1 - 2 * m);
  // A weak velocity prior on top: polynomials of degree < m cost nothing under the m-th
  // derivative, so without it a limb occluded at the end of a clip could drift off
  // quadratically; with it, such a limb holds its last pose.
  const double velocity_lambda_s =
      options.velocity_lambda * observations.rate / observations.duration();
  for (const auto& [order, weight] : {std::pair<int, double>{m, lambda_s}, {1, velocity_lambda_s}}) {
    if (!(weight > 0)) continue;
    for (const auto& node : residuals::SmoothnessQuadrature(basis, order)) {
      for (int c = 0; c < layout.num_chains(); ++c) {
        auto cost = residuals::SmoothnessPrior::Create(node, weight, c, &layout, &blocks);
        problem.AddResidualBlock(cost.release(), nullptr, blocks);
      }
    }
  }
  residuals::TermContext context;
  context.model = &model;
  context.basis = &basis;
  context.layout = &layout;
  context.start_time = observations.start_time();
  context.duration = observations.duration();
  context.frame_rate = observations.rate;
  context.frame_s = frame_s;
  context.problem = &problem;
  for (const auto& term : options.terms) term->AddTo(context);

  ceres::Solver::Options solver_options = options.solver;
  solver_options.num_threads = options.num_threads;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  VLOG(1) << summary.FullReport();
  *coefficients = layout.ToMatrix();
  SolveOutput output;
  if (!options.dump_jacobian.empty()) {
    problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, nullptr, &output.jacobian);
  }
  output.cost = summary.final_cost;
  output.iterations = static_cast<int>(summary.iterations.size()) - 1;
  output.seconds = summary.total_time_in_seconds;
  output.termination = ceres::TerminationTypeToString(summary.termination_type);
  return output;
}

std::vector<int> FunctionsPerLevel(const basis::MultiresolutionBasis& basis) {
  std::vector<int> counts(1 + basis.max_level() - basis.coarse_level(), 0);
  for (const auto& id : basis.active()) {
    counts[id.is_wavelet ? 1 + id.level - basis.coarse_level() : 0]++;
  }
  while (counts.size() > 1 && counts.back() == 0) counts.pop_back();
  return counts;
}

using FunctionKey = std::tuple<bool, int, int>;  // (is_wavelet, level, index)
FunctionKey KeyOf(const basis::FunctionId& id) { return {id.is_wavelet, id.level, id.index}; }

// Rows of `old_coefficients` carried over to the new active set; new functions start at zero.
Eigen::MatrixXd Remap(const std::vector<basis::FunctionId>& old_active,
                      const Eigen::MatrixXd& old_coefficients,
                      const basis::MultiresolutionBasis& basis) {
  std::map<FunctionKey, int> old_rows;
  for (size_t a = 0; a < old_active.size(); ++a) old_rows[KeyOf(old_active[a])] = static_cast<int>(a);
  Eigen::MatrixXd coefficients = Eigen::MatrixXd::Zero(basis.num_active(), old_coefficients.cols());
  for (int a = 0; a < basis.num_active(); ++a) {
    const auto it = old_rows.find(KeyOf(basis.active()[a]));
    if (it != old_rows.end()) coefficients.row(a) = old_coefficients.row(it->second);
  }
  return coefficients;
}

RoundSummary MakeRound(int round,
                       const basis::MultiresolutionBasis& basis,
                       const SolveOutput& solve,
                       const FitErrors& errors,
                       double seconds) {
  RoundSummary summary;
  summary.round = round;
  summary.functions_per_level = FunctionsPerLevel(basis);
  summary.num_functions = basis.num_active();
  summary.cost = solve.cost;
  summary.marker_rms_m = errors.marker_rms_m;
  summary.seconds = seconds;
  summary.iterations = solve.iterations;
  summary.termination = solve.termination;
  return summary;
}

void Record(const FitOptions& options, RoundSummary round, FitResult* result) {
  if (options.on_round) options.on_round(round);
  result->rounds.push_back(std::move(round));
}

Eigen::MatrixXd FilledSequentialPoses(const kinematics::Model& model,
                                      const Observations& observations,
                                      const FitOptions& options,
                                      const Eigen::MatrixXd& base_poses,
                                      std::set<int>* underdetermined,
                                      FitResult* result);

// Refinement step of the adaptive loop (§3.3): for every maximal run of `poor` frames, activates
// the wavelets of the coarsest level that has inactive, never-removed ones centred in (or next
// to) the run. `refined` receives the frames of the runs refined. @returns the number added.
int AddWaveletsWherePoor(const std::vector<bool>& poor,
                         const std::set<FunctionKey>& banned,
                         const std::vector<double>& frame_s,
                         basis::MultiresolutionBasis* basis,
                         std::vector<bool>* refined) {
  const int frames = static_cast<int>(poor.size());
  refined->assign(frames, false);
  int added = 0;
  for (int k = 0; k < frames;) {
    if (!poor[k]) {
      ++k;
      continue;
    }
    int end = k;
    while (end + 1 < frames && poor[end + 1]) ++end;
    for (int level = basis->coarse_level(); level < basis->max_level(); ++level) {
      // Centres of level-j wavelets are about 2^-j apart: a window one spacing wider on each
      // side always holds one, however short the bad interval.
      const double half_spacing = 1.0 / (1 << level);
      int added_here = 0;
      for (int index : basis->WaveletsCenteredIn(level, frame_s[k] - half_spacing, frame_s[end] + half_spacing)) {
        if (basis->ActiveIndex(level, index) >= 0 || banned.count({true, level, index})) continue;
        if (basis->AddWavelet(level, index)) ++added_here;
      }
      if (added_here > 0) {
        added += added_here;
        for (int i = k; i <= end; ++i) (*refined)[i] = true;
        break;
      }
    }
    k = end + 1;
  }
  return added;
}

// Intervals refined last time whose error fell by less than `min_improvement` stay at their
// resolution: the remaining error is model error, not missing resolution (paper §4). With the
// per-frame IK's errors at hand (`floor`, empty otherwise) that is checked: a frame fitted more
// than twice as badly as the IK fits it is not stalled, since a level too coarse for a periodic
// motion (a running stride) gains nothing until a finer one resolves it.
void MarkStalled(const std::vector<double>& per_frame_rms,
                 const std::vector<double>& previous_rms,
                 const std::vector<bool>& refined,
                 const std::vector<double>& floor,
                 double min_improvement,
                 std::vector<bool>* stalled) {
  if (previous_rms.empty()) return;
  for (size_t k = 0; k < per_frame_rms.size(); ++k) {
    if (!refined[k] || per_frame_rms[k] <= (1 - min_improvement) * previous_rms[k]) continue;
    if (!floor.empty() && per_frame_rms[k] > 2 * floor[k]) continue;
    (*stalled)[k] = true;
  }
}


// Extra levels for a clip of `duration` seconds: ceil(log2(duration / 5 s)), 0 up to 5 s.
int LevelShift(double duration) {
  return duration > 5.0 + 1e-9 ? static_cast<int>(std::ceil(std::log2(duration / 5.0) - 1e-12)) : 0;
}

bool FitBatch(const kinematics::Model& model,
              const Observations& observations,
              const FitOptions& options,
              const Eigen::MatrixXd& base_poses,
              FitResult* result) {
  const std::vector<double> frame_s = observations.NormalisedTimes();
  const bool adaptive = options.method == Method::kWavelet;
  // The levels are set for clips (windows) of up to 5 s. A longer one gets as many more levels
  // as it has doublings of 5 s, so that its coarse knots stay as far apart in seconds: a coarse
  // basis far coarser than the motion leads the first solve into wrong minima (a 20 s clip at
  // coarse level 3 ended 111 deg off in joint angles, at coarse level 5 within 0.4).
  const int shift = adaptive ? LevelShift(observations.duration()) : 0;
  const int coarse = adaptive ? std::min(options.coarse_level + shift, 12) : options.bspline_level;
  const int max_level = adaptive ? std::min(options.max_level + shift, 14) : options.bspline_level;
  basis::MultiresolutionBasis basis(options.degree, coarse, max_level);
  Eigen::MatrixXd poses = base_poses;
  std::vector<double> ik_rms;  // per-frame marker RMS of the sequential IK, when computed
  if (options.initial_guess == InitialGuess::kSequential) {
    // A good start keeps the limbs out of local minima that the rigid start (joints at zero)
    // falls into; the per-frame solves cost a small fraction of one batch iteration.
    FitResult scratch;
    std::set<int> underdetermined;
    poses = FilledSequentialPoses(model, observations, options, base_poses, &underdetermined, &scratch);
    ik_rms = ComputeFitErrors(model, observations,
                              Trajectory::FromSamples(observations.times, poses, model.dof_names()))
                 .per_frame_rms_m;
  }
  Eigen::MatrixXd coefficients = InitialCoefficients(model, basis, frame_s, poses);
  result->tolerance_m = options.tolerance_mm > 0 ? options.tolerance_mm * 1e-3 : DefaultToleranceM(observations);
  auto to_trajectory = [&](const Eigen::MatrixXd& c) {
    return Trajectory::FromBasis(basis, c, model.dof_names(), observations.start_time(),
                                 observations.duration());
  };

  std::set<FunctionKey> banned;          // removed once: never re-added (no oscillation)
  std::vector<bool> stalled(observations.num_frames(), false);
  std::vector<bool> refined(observations.num_frames(), false);
  std::vector<double> previous_rms;
  int added = 0, removed = 0;
  if (adaptive && options.refine_initial_guess && options.initial_guess == InitialGuess::kSequential) {
    // The first refinements, on the projected initial guess instead of solutions, without a
    // Ceres solve per level: a frame is refined while the projection fits its markers worse
    // than the tolerance and than the per-frame IK it projects (by 10 %), so the solve starts
    // at about the resolution the motion needs. (The stall rule of the solve rounds does not
    // apply here: a level too coarse for a periodic motion, e.g. a running stride, gains
    // nothing until a finer one resolves it.)
    std::vector<bool> poor(observations.num_frames()), guess_refined;
    for (;;) {
      const FitErrors guess = ComputeFitErrors(model, observations, to_trajectory(coefficients));
      VLOG(1) << "initial guess on " << basis.num_active() << " functions: marker RMS "
              << guess.marker_rms_m * 1e3 << " mm";
      for (int k = 0; k < observations.num_frames(); ++k) {
        poor[k] = guess.per_frame_rms_m[k] > std::max(result->tolerance_m, 1.1 * ik_rms[k]);
      }
      const int guess_added = AddWaveletsWherePoor(poor, banned, frame_s, &basis, &guess_refined);
      if (guess_added == 0) break;
      added += guess_added;
      coefficients = InitialCoefficients(model, basis, frame_s, poses);
    }
  }
  ceres::CRSMatrix last_jacobian;
  // The round with the lowest marker RMS: a last round that removed wavelets can end worse
  // than the one before (the stop rule sees the loss, but the solution is already gone).
  int best_round = -1;
  basis::MultiresolutionBasis best_basis = basis;
  Eigen::MatrixXd best_coefficients;
  ceres::CRSMatrix best_jacobian;
  for (int round = 0;; ++round) {
    const auto round_start = Clock::now();
    const SolveOutput solve =
        SolveFixedBasis(model, observations, frame_s, basis, options, &coefficients);
    result->iterations += solve.iterations;
    result->solver_seconds += solve.seconds;
    result->termination = solve.termination;
    result->final_cost = solve.cost;
    last_jacobian = solve.jacobian;
    const FitErrors errors = ComputeFitErrors(model, observations, to_trajectory(coefficients));
    RoundSummary summary = MakeRound(round, basis, solve, errors, SecondsSince(round_start));
    summary.added = added;
    summary.removed = removed;
    Record(options, std::move(summary), result);
    if (best_round < 0 || errors.marker_rms_m < result->rounds[best_round].marker_rms_m) {
      best_round = round;
      best_basis = basis;
      best_coefficients = coefficients;
      best_jacobian = last_jacobian;
    }
    if (!adaptive || round + 1 >= options.max_rounds) break;
    // Stable: the last change of the active set bought less than 1 % of marker RMS.
    if (round >= 1 && result->rounds[round - 1].marker_rms_m - errors.marker_rms_m <
                          0.01 * result->rounds[round - 1].marker_rms_m) {
      break;
    }

    // Intervals refined last round that did not improve enough stay at their resolution.
    MarkStalled(errors.per_frame_rms_m, previous_rms, refined, ik_rms, options.min_improvement, &stalled);
    previous_rms = errors.per_frame_rms_m;

    // Remove wavelets whose coefficients are all small (§3.3). Removal saves solver work, but
    // the complete levels the solve lifts to B-splines cost nothing extra per frame, and
    // removing one of their wavelets would make the next solve pay for every wavelet of them:
    // they are kept.
    const std::vector<basis::FunctionId> old_active = basis.active();
    const int keep_below = options.lift_complete_levels ? basis::LiftedBasis(basis).level() : basis.coarse_level();
    removed = 0;
    for (size_t a = 0; a < old_active.size(); ++a) {
      const auto& id = old_active[a];
      if (!id.is_wavelet || id.level < keep_below) continue;
      if (coefficients.row(a).cwiseAbs().maxCoeff() < options.coefficient_threshold) {
        basis.RemoveWavelet(id.level, id.index);
        banned.insert(KeyOf(id));
        ++removed;
      }
    }
    // Add the next finer wavelets centred where the fit is poor.
    std::vector<bool> poor(observations.num_frames());
    for (int k = 0; k < observations.num_frames(); ++k) {
      poor[k] = errors.per_frame_rms_m[k] > result->tolerance_m && !stalled[k];
    }
    added = AddWaveletsWherePoor(poor, banned, frame_s, &basis, &refined);
    if (added == 0 && removed == 0) break;
    coefficients = Remap(old_active, coefficients, basis);
  }
  const RoundSummary& last = result->rounds.back();
  if (adaptive && last.marker_rms_m > 1.01 * result->rounds[best_round].marker_rms_m) {
    basis = best_basis;
    coefficients = best_coefficients;
    last_jacobian = best_jacobian;
    result->final_cost = result->rounds[best_round].cost;
    result->termination = result->rounds[best_round].termination;
    result->best_round = best_round;
  } else {
    result->best_round = static_cast<int>(result->rounds.size()) - 1;
  }
  result->trajectory = to_trajectory(coefficients);
  if (!options.dump_jacobian.empty()) result->jacobian = JacobianText(last_jacobian);
  return true;
}

// Per-frame inverse kinematics (criterion (2) at one frame) with Ceres, from `q`.
class FrameSolver {
 public:
  FrameSolver(const kinematics::Model& model, const Observations& observations, const FitOptions& options)
      : model_(model), observations_(observations), options_(options) {
    solver_options_ = options.solver;
    solver_options_.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    solver_options_.num_threads = 1;
  }

  // Solves frame k from *q; restarts each limb chain from `restarts` random poses inside the
  // limits (that chain alone, the rest fixed) and keeps the best, so a start far from the
  // performer's pose does not leave an arm in a local minimum. @returns the final cost.
  double Solve(int k, int restarts, std::mt19937* rng, Eigen::VectorXd* q) {
    const int begin = observations_.frame_begin[k], end = observations_.frame_begin[k + 1];
    if (end == begin) return 0;
    // Joint limits as bounds: the IK of a humanoid has exact alternative solutions (Euler-angle
    // twins, 2 pi turns) that only the limits rule out.
    for (int dof = 6; dof < model_.num_dofs(); ++dof) {
      const auto& limits = model_.dof_limits(dof);
      if (limits.has_position) (*q)[dof] = std::clamp((*q)[dof], limits.lower, limits.upper);
    }
    residuals::CoefficientLayout layout(1, model_.dof_chains());
    layout.FromMatrix(q->transpose());
    residuals::FrameKinematics cache(&model_, &layout, {residuals::FrameBasis{{0}, {1.0}}}, 1);
    ceres::Problem::Options problem_options;
    problem_options.evaluation_callback = &cache;
    ceres::Problem problem(problem_options);
    ceres::LossFunction* loss = MakeLoss(options_);
    std::vector<double*> blocks;
    for (int i = begin; i < end; ++i) {
      const Observation& o = observations_.list[i];
      auto cost = residuals::MarkerResidual::Create(&cache, &layout, 0, o.marker, o.y_W, &blocks);
      problem.AddResidualBlock(cost.release(), loss, blocks);
    }
    for (int c = 0; c < layout.num_chains(); ++c) {
      double* block = layout.block(0, c);
      if (!problem.HasParameterBlock(block)) continue;
      for (int p = 0; p < layout.chain_size(c); ++p) {
        const auto& limits = model_.dof_limits(layout.chain_dofs(c)[p]);
        if (!limits.has_position) continue;
        problem.SetParameterLowerBound(block, p, limits.lower);
        problem.SetParameterUpperBound(block, p, limits.upper);
      }
    }
    double cost = Run(&problem);
    for (int c = 1; c < layout.num_chains() && restarts > 0; ++c) {
      double* block = layout.block(0, c);
      if (!problem.HasParameterBlock(block)) continue;
      std::vector<double*> all;
      problem.GetParameterBlocks(&all);
      for (double* other : all) {
        if (other != block) problem.SetParameterBlockConstant(other);
      }
      const std::vector<double> best_start(block, block + layout.chain_size(c));
      std::vector<double> best(best_start);
      for (int trial = 0; trial < restarts; ++trial) {
        for (int p = 0; p < layout.chain_size(c); ++p) {
          const auto& limits = model_.dof_limits(layout.chain_dofs(c)[p]);
          const double lower = limits.has_position ? limits.lower : -M_PI;
          const double upper = limits.has_position ? limits.upper : M_PI;
          block[p] = std::uniform_real_distribution<double>(lower, upper)(*rng);
        }
        const double trial_cost = Run(&problem);
        if (trial_cost < cost) {
          cost = trial_cost;
          best.assign(block, block + layout.chain_size(c));
        }
      }
      std::copy(best.begin(), best.end(), block);
      for (double* other : all) problem.SetParameterBlockVariable(other);
    }
    if (restarts > 0) cost = Run(&problem);
    *q = layout.ToMatrix().row(0).transpose();
    return cost;
  }

  int iterations() const { return iterations_; }
  double seconds() const { return seconds_; }
  const std::string& termination() const { return termination_; }

 private:
  double Run(ceres::Problem* problem) {
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options_, problem, &summary);
    iterations_ += static_cast<int>(summary.iterations.size()) - 1;
    seconds_ += summary.total_time_in_seconds;
    termination_ = ceres::TerminationTypeToString(summary.termination_type);
    return summary.final_cost;
  }

  const kinematics::Model& model_;
  const Observations& observations_;
  const FitOptions& options_;
  ceres::Solver::Options solver_options_;
  int iterations_ = 0;
  double seconds_ = 0;
  std::string termination_;
};

// The sequential baseline of §2: criterion (2) minimised frame by frame, warm-started from the
// previous frame (the first from the rigid fit of the base, with restarts of every limb). A
// frame whose error jumps far above the running typical error is solved again with restarts.
// `determined[k][dof]` says whether some visible marker depended on that DOF.
Eigen::MatrixXd SequentialPoses(const kinematics::Model& model,
                                const Observations& observations,
                                const FitOptions& options,
                                const Eigen::MatrixXd& base_poses,
                                std::vector<std::vector<bool>>* determined,
                                FitResult* result) {
  const int frames = observations.num_frames();
  const int dofs = model.num_dofs();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(dofs);
  q.head<6>() = base_poses.row(0).transpose();
  for (int dof = 6; dof < dofs; ++dof) {
    const auto& limits = model.dof_limits(dof);
    if (limits.has_position) q[dof] = std::clamp(0.0, limits.lower, limits.upper);
  }
  FrameSolver solver(model, observations, options);
  std::mt19937 rng(options.seed);
  Eigen::MatrixXd samples(frames, dofs);
  determined->assign(frames, std::vector<bool>(dofs, false));
  std::vector<double> recent;
  bool started = false;
  for (int k = 0; k < frames; ++k) {
    const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
    for (int i = begin; i < end; ++i) {
      for (int dof : model.marker_dofs(observations.list[i].marker)) (*determined)[k][dof] = true;
    }
    if (end - begin < 3) std::fill((*determined)[k].begin(), (*determined)[k].end(), false);
    if (end > begin) {
      const Eigen::VectorXd warm = q;
      double cost = solver.Solve(k, started ? 0 : options.restarts, &rng, &q);
      const double rms = std::sqrt(2 * cost / (end - begin));
      if (started && !recent.empty()) {
        std::vector<double> sorted(recent);
        std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
        if (rms > std::max(3 * sorted[sorted.size() / 2], 0.01) && options.restarts > 0) {
          Eigen::VectorXd retry = warm;
          const double retry_cost = solver.Solve(k, options.restarts, &rng, &retry);
          if (retry_cost < cost) {
            q = retry;
            cost = retry_cost;
          }
        }
      }
      recent.push_back(std::sqrt(2 * cost / (end - begin)));
      if (recent.size() > 30) recent.erase(recent.begin());
      started = true;
    }
    samples.row(k) = q.transpose();
  }
  result->iterations += solver.iterations();
  result->solver_seconds += solver.seconds();
  result->termination = solver.termination();
  return samples;
}

// SequentialPoses with each DOF, where it was undetermined, filled by cubic interpolation of
// its recovered values (paper §4: the sequential approach interpolates over occlusions).
Eigen::MatrixXd FilledSequentialPoses(const kinematics::Model& model,
                                      const Observations& observations,
                                      const FitOptions& options,
                                      const Eigen::MatrixXd& base_poses,
                                      std::set<int>* underdetermined,
                                      FitResult* result) {
  const int frames = observations.num_frames();
  const int dofs = model.num_dofs();
  std::vector<std::vector<bool>> determined;
  Eigen::MatrixXd samples = SequentialPoses(model, observations, options, base_poses, &determined, result);
  for (int dof = 0; dof < dofs; ++dof) {
    std::vector<double> times;
    std::vector<double> values;
    for (int k = 0; k < frames; ++k) {
      if (determined[k][dof]) {
        times.push_back(observations.times[k]);
        values.push_back(samples(k, dof));
      } else {
        underdetermined->insert(k);
      }
    }
    if (times.size() < 2 || times.size() == static_cast<size_t>(frames)) continue;
    const Trajectory fill = Trajectory::FromSamples(
        times, Eigen::Map<Eigen::VectorXd>(values.data(), values.size()), {"q"});
    for (int k = 0; k < frames; ++k) {
      if (!determined[k][dof]) samples(k, dof) = fill.Evaluate({observations.times[k]}, 0)(0, 0);
    }
  }
  return samples;
}

bool FitSequential(const kinematics::Model& model,
                   const Observations& observations,
                   const FitOptions& options,
                   const Eigen::MatrixXd& base_poses,
                   FitResult* result) {
  const auto start = Clock::now();
  const int frames = observations.num_frames();
  std::set<int> underdetermined;
  const Eigen::MatrixXd samples =
      FilledSequentialPoses(model, observations, options, base_poses, &underdetermined, result);
  result->underdetermined_frames.assign(underdetermined.begin(), underdetermined.end());
  result->trajectory = Trajectory::FromSamples(observations.times, samples, model.dof_names());
  const FitErrors errors = ComputeFitErrors(model, observations, result->trajectory);
  const double cost = 0.5 * errors.marker_rms_m * errors.marker_rms_m * errors.observations;
  result->final_cost = cost;
  RoundSummary round;
  round.num_functions = frames;
  round.functions_per_level = {frames};
  round.cost = cost;
  round.marker_rms_m = errors.marker_rms_m;
  round.seconds = SecondsSince(start);
  round.iterations = result->iterations;
  round.termination = result->termination;
  Record(options, std::move(round), result);
  return true;
}

}  // namespace

bool ParseBlockLayout(const std::string& text, BlockLayout* layout) {
  if (text == "function") *layout = BlockLayout::kFunction;
  else if (text == "chain") *layout = BlockLayout::kChain;
  else if (text == "dof") *layout = BlockLayout::kDof;
  else return false;
  return true;
}

std::vector<std::vector<int>> LayoutChains(const kinematics::Model& model, BlockLayout layout) {
  if (layout == BlockLayout::kChain) return model.dof_chains();
  std::vector<std::vector<int>> chains;
  for (int dof = 0; dof < model.num_dofs(); ++dof) {
    if (layout == BlockLayout::kDof || chains.empty()) chains.emplace_back();
    chains.back().push_back(dof);
  }
  return chains;
}

bool ParseMethod(const std::string& text, Method* method) {
  if (text == "wavelet") *method = Method::kWavelet;
  else if (text == "bspline") *method = Method::kBSpline;
  else if (text == "sequential") *method = Method::kSequential;
  else return false;
  return true;
}

std::string MethodName(Method method) {
  switch (method) {
    case Method::kWavelet: return "wavelet";
    case Method::kBSpline: return "bspline";
    case Method::kSequential: return "sequential";
  }
  return "unknown";
}

FitOptions::FitOptions() {
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver.max_num_iterations = 50;
  solver.function_tolerance = 1e-5;
  solver.gradient_tolerance = 1e-10;
  solver.parameter_tolerance = 1e-8;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
}

bool FitOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    *error = message;
    return false;
  };
  if (degree < 1 || degree > 5) return fail("--degree must be 1..5, got " + std::to_string(degree));
  if (coarse_level < 0 || coarse_level > 12)
    return fail("--coarse_level must be 0..12, got " + std::to_string(coarse_level));
  if (max_level < coarse_level || max_level > 14)
    return fail("--max_level must be between --coarse_level and 14, got " + std::to_string(max_level));
  if (bspline_level < 0 || bspline_level > 14)
    return fail("--level must be 0..14, got " + std::to_string(bspline_level));
  if (!(lambda >= 0) || !std::isfinite(lambda)) return fail("--lambda must be >= 0");
  if (!(velocity_lambda >= 0) || !std::isfinite(velocity_lambda)) return fail("--velocity_lambda must be >= 0");
  if (smooth_order != 2 && smooth_order != 3) return fail("--smooth_order must be 2 or 3");
  if (smooth_order > degree) return fail("--smooth_order must not exceed --degree");
  if (!(coefficient_threshold >= 0)) return fail("--coefficient_threshold must be >= 0");
  if (!std::isfinite(tolerance_mm)) return fail("--tolerance_mm must be finite");
  if (!(min_improvement >= 0 && min_improvement < 1)) return fail("--min_improvement must be in [0, 1)");
  if (max_rounds < 1) return fail("--max_rounds must be >= 1");
  if (robust_loss != "none" && robust_loss != "huber" && robust_loss != "cauchy")
    return fail("--robust_loss must be none, huber or cauchy, got '" + robust_loss + "'");
  if (!(robust_scale_mm > 0)) return fail("--robust_scale_mm must be > 0");
  if (num_threads < 1) return fail("--num_threads must be >= 1");
  std::string ceres_error;
  if (!solver.IsValid(&ceres_error)) return fail("invalid Ceres options: " + ceres_error);
  if ((solver.linear_solver_type == ceres::SPARSE_NORMAL_CHOLESKY ||
       solver.linear_solver_type == ceres::SPARSE_SCHUR) &&
      !ceres::IsSparseLinearAlgebraLibraryTypeAvailable(solver.sparse_linear_algebra_library_type)) {
    return fail(std::string("sparse backend ") +
                ceres::SparseLinearAlgebraLibraryTypeToString(solver.sparse_linear_algebra_library_type) +
                " is not available in this Ceres build");
  }
  return true;
}

double DefaultToleranceM(const Observations& observations) {
  return std::max(0.05e-3, 1.25 * std::sqrt(3.0) * EstimateMarkerNoise(observations));
}

double EstimateMarkerNoise(const Observations& observations) {
  // Fourth differences of each marker's path over five consecutive visible frames: smooth motion
  // contributes d^4y/dt^4 dt^4 (micrometres at mocap rates), white noise of standard deviation
  // sigma per coordinate a variance of 70 sigma^2 (1 + 16 + 36 + 16 + 1); the median keeps fast
  // movements and outliers from dominating.
  std::map<int, std::vector<std::pair<int, Eigen::Vector3d>>> paths;
  for (const Observation& o : observations.list) paths[o.marker].push_back({o.frame, o.y_W});
  std::vector<double> magnitudes;
  for (const auto& [marker, path] : paths) {
    (void)marker;
    for (size_t i = 4; i < path.size(); ++i) {
      if (path[i].first != path[i - 4].first + 4) continue;
      const Eigen::Vector3d d4 = path[i].second - 4 * path[i - 1].second + 6 * path[i - 2].second -
                                 4 * path[i - 3].second + path[i - 4].second;
      for (int c = 0; c < 3; ++c) magnitudes.push_back(std::abs(d4[c]));
    }
  }
  if (magnitudes.empty()) return 0;
  std::nth_element(magnitudes.begin(), magnitudes.begin() + magnitudes.size() / 2, magnitudes.end());
  return 1.4826 * magnitudes[magnitudes.size() / 2] / std::sqrt(70.0);
}

FitErrors ComputeFitErrors(const kinematics::Model& model,
                           const Observations& observations,
                           const Trajectory& trajectory) {
  FitErrors errors;
  const int frames = observations.num_frames();
  const int markers = static_cast<int>(model.markers().size());
  const Eigen::MatrixXd q = trajectory.Evaluate(observations.times, 0);
  kinematics::ModelData data(model);
  errors.per_frame_rms_m.assign(frames, 0.0);
  errors.per_frame_error_m.assign(frames, 0.0);
  std::vector<double> marker_sum(markers, 0.0);
  std::vector<int> marker_count(markers, 0);
  double total = 0;
  for (int k = 0; k < frames; ++k) {
    const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
    if (begin == end) continue;
    kinematics::ForwardKinematics(model, q.row(k).transpose(), &data);
    double frame_sum = 0;
    for (int i = begin; i < end; ++i) {
      const Observation& o = observations.list[i];
      const double e2 = (data.p_WM[o.marker] - o.y_W).squaredNorm();
      frame_sum += e2;
      marker_sum[o.marker] += e2;
      marker_count[o.marker]++;
      errors.max_error_m = std::max(errors.max_error_m, std::sqrt(e2));
    }
    const int n = end - begin;
    total += frame_sum;
    errors.per_frame_rms_m[k] = std::sqrt(frame_sum / n);
    errors.per_frame_error_m[k] = std::sqrt(frame_sum) / n;
  }
  errors.observations = static_cast<int>(observations.list.size());
  errors.marker_rms_m = errors.observations > 0 ? std::sqrt(total / errors.observations) : 0;
  errors.per_marker_rms_m.resize(markers);
  for (int j = 0; j < markers; ++j) {
    errors.per_marker_rms_m[j] =
        marker_count[j] > 0 ? std::sqrt(marker_sum[j] / marker_count[j]) : std::nan("");
  }
  return errors;
}

bool FitTrajectory(const kinematics::Model& model,
                   const Observations& observations,
                   const FitOptions& options,
                   FitResult* result,
                   std::string* error) {
  const auto start = Clock::now();
  *result = FitResult();
  if (!options.IsValid(error)) return false;
  if (model.markers().empty()) {
    *error = "the model has no markers (give --markerset)";
    return false;
  }
  const Eigen::MatrixXd base_poses = InitialBasePoses(model, observations, options.base_rotation_reference);
  if (base_poses.rows() == 0) {
    *error = "no frame has 3 visible markers on one body: cannot place the floating base";
    return false;
  }
  const bool ok = options.method == Method::kSequential
                      ? FitSequential(model, observations, options, base_poses, result)
                      : FitBatch(model, observations, options, base_poses, result);
  result->total_seconds = SecondsSince(start);
  return ok;
}

}  // namespace wavefit::core
