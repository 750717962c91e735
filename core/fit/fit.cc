#include "core/fit/fit.h"

#include "core/fit/fit_errors.h"

#include <chrono>

#include "core/fit/adaptive_fit.h"
#include "core/fit/frame_ik.h"
#include "core/fit/initial_guess.h"

namespace wavefit::core {

namespace {

using Clock = std::chrono::steady_clock;

bool FitSequential(const kinematics::Model& model,
                   const Observations& observations,
                   const FitOptions& options,
                   const Eigen::MatrixXd& base_poses,
                   FitResult* result,
                   std::string* error) {
  const auto start = Clock::now();
  FrameIkResult ik;
  if (!SolveFrameIk(model, observations, options.frame_ik, base_poses, &ik, error)) return false;
  result->iterations = ik.iterations;
  result->solver_seconds = ik.seconds;
  result->termination = ik.termination;
  result->underdetermined_frames = std::move(ik.underdetermined_frames);
  result->trajectory =
      std::make_shared<const SampledTrajectory>(observations.times, ik.poses, model.dof_names());
  // The spline interpolates the poses, so the IK's own errors are the trajectory's at the frames.
  const FitErrors& errors = ik.errors;
  const double cost = 0.5 * errors.marker_rms_m * errors.marker_rms_m * errors.observations;
  result->final_cost = cost;
  RoundSummary round;
  round.num_functions = observations.num_frames();
  round.functions_per_level = {observations.num_frames()};
  round.cost = cost;
  round.marker_rms_m = errors.marker_rms_m;
  round.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  round.iterations = result->iterations;
  round.termination = result->termination;
  if (options.on_round) options.on_round(round);
  result->rounds.push_back(std::move(round));
  return true;
}

}  // namespace

bool FitTrajectory(const kinematics::Model& model,
                   const Observations& observations,
                   const FitOptions& options,
                   FitResult* result,
                   std::string* error) {
  const auto start = Clock::now();
  *result = FitResult();
  if (!options.IsValid(error)) return false;
  if (model.markers().empty()) {
    *error = "the model has no markers (give a marker set)";
    return false;
  }
  const Eigen::MatrixXd base_poses =
      InitialBasePoses(model, observations, options.base_rotation_reference);
  if (base_poses.rows() == 0) {
    *error = "no frame has 3 visible markers on one body: cannot place the floating base";
    return false;
  }
  if (options.method == Method::kSequential) {
    if (!FitSequential(model, observations, options, base_poses, result, error)) return false;
  } else {
    if (!FitAdaptive(model, observations, options, base_poses, result, error)) return false;
    result->underdetermined_frames = UnderdeterminedFrames(model, observations);
  }
  result->total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return true;
}

}  // namespace wavefit::core
