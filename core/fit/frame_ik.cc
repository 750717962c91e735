#include "core/fit/frame_ik.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "core/fit/fit_errors.h"
#include "core/fit/initial_guess.h"
#include "core/fit/trajectory.h"
#include "residuals/coefficient_layout.h"
#include "residuals/frame_kinematics.h"
#include "residuals/marker_residual.h"

namespace wavefit::core {

namespace {

// Per-frame inverse kinematics (criterion (2) at one frame) with Ceres, from `q`.
class FrameSolver {
 public:
  FrameSolver(const kinematics::Model& model,
              const Observations& observations,
              const FrameIkOptions& options)
      : model_(model), observations_(observations), options_(options) {
    solver_options_ = options.solver;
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
    ceres::LossFunction* loss = MakeLossFunction(options_.loss);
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
  const FrameIkOptions& options_;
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
                                const FrameIkOptions& options,
                                const Eigen::MatrixXd& base_poses,
                                std::vector<std::vector<bool>>* determined,
                                FrameIkResult* result) {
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
  *determined = DeterminedDofs(model, observations);
  std::vector<double> recent;
  bool started = false;
  for (int k = 0; k < frames; ++k) {
    const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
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
  result->seconds += solver.seconds();
  result->termination = solver.termination();
  return samples;
}

}  // namespace

std::vector<std::vector<bool>> DeterminedDofs(const kinematics::Model& model,
                                              const Observations& observations) {
  std::vector<std::vector<bool>> determined = ObservedDofs(model, observations);
  for (int k = 0; k < observations.num_frames(); ++k) {
    // Fewer than 3 markers cannot fix even the base.
    if (observations.frame_begin[k + 1] - observations.frame_begin[k] < 3) {
      determined[k].assign(model.num_dofs(), false);
    }
  }
  return determined;
}

std::vector<int> UnderdeterminedFrames(const kinematics::Model& model,
                                       const Observations& observations) {
  std::vector<int> frames;
  const std::vector<std::vector<bool>> determined = DeterminedDofs(model, observations);
  for (int k = 0; k < observations.num_frames(); ++k) {
    if (std::find(determined[k].begin(), determined[k].end(), false) != determined[k].end())
      frames.push_back(k);
  }
  return frames;
}

bool SolveFrameIk(const kinematics::Model& model,
                  const Observations& observations,
                  const FrameIkOptions& options,
                  const Eigen::MatrixXd& base_poses,
                  FrameIkResult* result,
                  std::string* error) {
  *result = FrameIkResult();
  if (!options.IsValid(error)) return false;
  const int frames = observations.num_frames();
  const int dofs = model.num_dofs();
  if (base_poses.rows() != frames || base_poses.cols() < 6) {
    *error = "base_poses must have one row of 6 per frame";
    return false;
  }
  std::vector<std::vector<bool>> determined;
  std::set<int> underdetermined;
  // Each DOF, where it was undetermined, is filled by cubic interpolation of its recovered
  // values (paper §4: the sequential approach interpolates over occlusions).
  Eigen::MatrixXd samples =
      SequentialPoses(model, observations, options, base_poses, &determined, result);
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
    const SampledTrajectory fill(
        times, Eigen::Map<Eigen::VectorXd>(values.data(), values.size()), {"q"});
    for (int k = 0; k < frames; ++k) {
      if (!determined[k][dof]) samples(k, dof) = fill.Evaluate({observations.times[k]}, 0)(0, 0);
    }
  }
  result->underdetermined_frames.assign(underdetermined.begin(), underdetermined.end());
  result->errors = ComputeFitErrors(model, observations, samples);
  result->poses = std::move(samples);
  return true;
}

bool SolveFrameIk(const kinematics::Model& model,
                  const Observations& observations,
                  const FrameIkOptions& options,
                  FrameIkResult* result,
                  std::string* error,
                  const Eigen::Vector3d& base_rotation_reference) {
  const Eigen::MatrixXd base_poses = InitialBasePoses(model, observations, base_rotation_reference);
  if (base_poses.rows() == 0) {
    *error = "no frame has 3 visible markers on one body: cannot place the floating base";
    return false;
  }
  return SolveFrameIk(model, observations, options, base_poses, result, error);
}

}  // namespace wavefit::core
