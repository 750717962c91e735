#include "core/fit.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "core/initial_guess.h"
#include "kinematics/forward_kinematics.h"
#include "residuals/coefficient_layout.h"
#include "residuals/frame_kinematics.h"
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
};

// One Ceres solve of eq. (5) over the coefficients of a fixed basis, warm-started from
// `coefficients` (active functions x DOFs), which receives the solution.
SolveOutput SolveFixedBasis(const kinematics::Model& model,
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

  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback = &cache;
  ceres::Problem problem(problem_options);
  ceres::LossFunction* loss = MakeLoss(options);
  std::vector<double*> blocks;
  for (const Observation& o : observations.list) {
    auto cost = residuals::MarkerResidual::Create(&cache, &layout, o.frame, o.marker, o.y_W, &blocks);
    problem.AddResidualBlock(cost.release(), loss, blocks);
  }
  // Prior: lambda/2 rate int |q^(m)(t)|^2 dt = lambda/2 rate T^(1-2m) int |f^(m)(s)|^2 ds.
  const int m = options.smooth_order;
  const double lambda_s =
      options.lambda * observations.rate * std::pow(observations.duration(), 1 - 2 * m);
  if (lambda_s > 0) {
    for (const auto& node : residuals::SmoothnessQuadrature(basis, m)) {
      for (int c = 0; c < layout.num_chains(); ++c) {
        auto cost = residuals::SmoothnessPrior::Create(node, lambda_s, c, &layout, &blocks);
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
  *coefficients = layout.ToMatrix();
  SolveOutput output;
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

bool FitBatch(const kinematics::Model& model,
              const Observations& observations,
              const FitOptions& options,
              const Eigen::MatrixXd& base_poses,
              FitResult* result) {
  const std::vector<double> frame_s = observations.NormalisedTimes();
  const bool adaptive = options.method == Method::kWavelet;
  const int coarse = adaptive ? options.coarse_level : options.bspline_level;
  const int max_level = adaptive ? options.max_level : options.bspline_level;
  basis::MultiresolutionBasis basis(options.degree, coarse, max_level);
  Eigen::MatrixXd coefficients = InitialCoefficients(model, basis, frame_s, base_poses);
  const double noise = EstimateMarkerNoise(observations);
  result->tolerance_m = options.tolerance_mm > 0 ? options.tolerance_mm * 1e-3
                                                 : std::max(0.5e-3, 2 * std::sqrt(3.0) * noise);
  auto to_trajectory = [&](const Eigen::MatrixXd& c) {
    return Trajectory::FromBasis(basis, c, model.dof_names(), observations.start_time(),
                                 observations.duration());
  };

  std::set<FunctionKey> banned;          // removed once: never re-added (no oscillation)
  std::vector<bool> stalled(observations.num_frames(), false);
  std::vector<bool> refined(observations.num_frames(), false);
  std::vector<double> previous_rms;
  int added = 0, removed = 0;
  for (int round = 0;; ++round) {
    const auto round_start = Clock::now();
    const SolveOutput solve =
        SolveFixedBasis(model, observations, frame_s, basis, options, &coefficients);
    result->iterations += solve.iterations;
    result->solver_seconds += solve.seconds;
    result->termination = solve.termination;
    result->final_cost = solve.cost;
    const FitErrors errors = ComputeFitErrors(model, observations, to_trajectory(coefficients));
    RoundSummary summary = MakeRound(round, basis, solve, errors, SecondsSince(round_start));
    summary.added = added;
    summary.removed = removed;
    Record(options, std::move(summary), result);
    if (!adaptive || round + 1 >= options.max_rounds) break;

    // Intervals refined last round that did not improve enough stay at their resolution.
    for (int k = 0; k < observations.num_frames(); ++k) {
      if (refined[k] && !previous_rms.empty() &&
          errors.per_frame_rms_m[k] > (1 - options.min_improvement) * previous_rms[k]) {
        stalled[k] = true;
      }
    }
    previous_rms = errors.per_frame_rms_m;

    // Remove wavelets whose coefficients are all small (§3.3).
    const std::vector<basis::FunctionId> old_active = basis.active();
    removed = 0;
    for (size_t a = 0; a < old_active.size(); ++a) {
      const auto& id = old_active[a];
      if (!id.is_wavelet) continue;
      if (coefficients.row(a).cwiseAbs().maxCoeff() < options.coefficient_threshold) {
        basis.RemoveWavelet(id.level, id.index);
        banned.insert(KeyOf(id));
        ++removed;
      }
    }
    // Add the next finer wavelets centred where the fit is poor.
    added = 0;
    std::fill(refined.begin(), refined.end(), false);
    const int frames = observations.num_frames();
    for (int k = 0; k < frames;) {
      if (!(errors.per_frame_rms_m[k] > result->tolerance_m) || stalled[k]) {
        ++k;
        continue;
      }
      int end = k;
      while (end + 1 < frames && errors.per_frame_rms_m[end + 1] > result->tolerance_m && !stalled[end + 1]) ++end;
      for (int level = basis.coarse_level(); level < basis.max_level(); ++level) {
        // Centres of level-j wavelets are about 2^-j apart: a window one spacing wider on each
        // side always holds one, however short the bad interval.
        const double half_spacing = 1.0 / (1 << level);
        int added_here = 0;
        for (int index : basis.WaveletsCenteredIn(level, frame_s[k] - half_spacing, frame_s[end] + half_spacing)) {
          if (basis.ActiveIndex(level, index) >= 0 || banned.count({true, level, index})) continue;
          if (basis.AddWavelet(level, index)) ++added_here;
        }
        if (added_here > 0) {
          added += added_here;
          for (int i = k; i <= end; ++i) refined[i] = true;
          break;
        }
      }
      k = end + 1;
    }
    if (added == 0 && removed == 0) break;
    coefficients = Remap(old_active, coefficients, basis);
  }
  result->trajectory = to_trajectory(coefficients);
  return true;
}

bool FitSequential(const kinematics::Model& model,
                   const Observations& observations,
                   const FitOptions& options,
                   const Eigen::MatrixXd& base_poses,
                   FitResult* result) {
  const auto start = Clock::now();
  const int frames = observations.num_frames();
  const int dofs = model.num_dofs();
  // Frame 0 starts from the rigid fit of the base with the joints at zero, clamped into limits.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(dofs);
  q.head<6>() = base_poses.row(0).transpose();
  for (int dof = 6; dof < dofs; ++dof) {
    const auto& limits = model.dof_limits(dof);
    if (limits.has_position) q[dof] = std::clamp(0.0, limits.lower, limits.upper);
  }
  ceres::Solver::Options solver_options = options.solver;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.num_threads = 1;
  Eigen::MatrixXd samples(frames, dofs);
  std::vector<std::vector<bool>> determined(frames, std::vector<bool>(dofs, false));
  for (int k = 0; k < frames; ++k) {
    const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
    for (int i = begin; i < end; ++i) {
      for (int dof : model.marker_dofs(observations.list[i].marker)) determined[k][dof] = true;
    }
    if (end - begin < 3) std::fill(determined[k].begin(), determined[k].end(), false);
    if (end - begin > 0) {
      residuals::CoefficientLayout layout(1, model.dof_chains());
      layout.FromMatrix(q.transpose());
      residuals::FrameKinematics cache(&model, &layout, {residuals::FrameBasis{{0}, {1.0}}}, 1);
      ceres::Problem::Options problem_options;
      problem_options.evaluation_callback = &cache;
      ceres::Problem problem(problem_options);
      ceres::LossFunction* loss = MakeLoss(options);
      std::vector<double*> blocks;
      for (int i = begin; i < end; ++i) {
        const Observation& o = observations.list[i];
        auto cost = residuals::MarkerResidual::Create(&cache, &layout, 0, o.marker, o.y_W, &blocks);
        problem.AddResidualBlock(cost.release(), loss, blocks);
      }
      ceres::Solver::Summary summary;
      ceres::Solve(solver_options, &problem, &summary);
      result->iterations += static_cast<int>(summary.iterations.size()) - 1;
      result->solver_seconds += summary.total_time_in_seconds;
      result->final_cost += summary.final_cost;
      result->termination = ceres::TerminationTypeToString(summary.termination_type);
      q = layout.ToMatrix().row(0).transpose();
    }
    samples.row(k) = q.transpose();
  }
  // Fill each DOF where it was undetermined by cubic interpolation of its recovered values.
  std::set<int> underdetermined;
  for (int dof = 0; dof < dofs; ++dof) {
    std::vector<double> times;
    std::vector<double> values;
    for (int k = 0; k < frames; ++k) {
      if (determined[k][dof]) {
        times.push_back(observations.times[k]);
        values.push_back(samples(k, dof));
      } else {
        underdetermined.insert(k);
      }
    }
    if (times.size() < 2 || times.size() == static_cast<size_t>(frames)) continue;
    const Trajectory fill = Trajectory::FromSamples(
        times, Eigen::Map<Eigen::VectorXd>(values.data(), values.size()), {"q"});
    for (int k = 0; k < frames; ++k) {
      if (!determined[k][dof]) samples(k, dof) = fill.Evaluate({observations.times[k]}, 0)(0, 0);
    }
  }
  result->underdetermined_frames.assign(underdetermined.begin(), underdetermined.end());
  result->trajectory = Trajectory::FromSamples(observations.times, samples, model.dof_names());
  const FitErrors errors = ComputeFitErrors(model, observations, result->trajectory);
  RoundSummary round;
  round.num_functions = frames;
  round.functions_per_level = {frames};
  round.cost = result->final_cost;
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

double EstimateMarkerNoise(const Observations& observations) {
  // Second differences of each marker's path over three consecutive visible frames: for white
  // noise of standard deviation sigma per coordinate their variance is 6 sigma^2; the median
  // keeps fast motion from dominating.
  std::map<int, std::vector<std::pair<int, Eigen::Vector3d>>> paths;
  for (const Observation& o : observations.list) paths[o.marker].push_back({o.frame, o.y_W});
  std::vector<double> magnitudes;
  for (const auto& [marker, path] : paths) {
    (void)marker;
    for (size_t i = 2; i < path.size(); ++i) {
      if (path[i].first != path[i - 1].first + 1 || path[i - 1].first != path[i - 2].first + 1) continue;
      const Eigen::Vector3d d2 = path[i].second - 2 * path[i - 1].second + path[i - 2].second;
      for (int c = 0; c < 3; ++c) magnitudes.push_back(std::abs(d2[c]));
    }
  }
  if (magnitudes.empty()) return 0;
  std::nth_element(magnitudes.begin(), magnitudes.begin() + magnitudes.size() / 2, magnitudes.end());
  return 1.4826 * magnitudes[magnitudes.size() / 2] / std::sqrt(6.0);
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
  const Eigen::MatrixXd base_poses = InitialBasePoses(model, observations);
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
