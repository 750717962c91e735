#include "core/robot/robot_stage.h"

#include <chrono>
#include <cmath>
#include <ctime>

#include "core/fit/basis_problem.h"
#include "core/fit/initial_guess.h"
#include "core/fit/windowed_fit.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/so3.h"
#include "residuals/foot_contact.h"
#include "residuals/joint_tracking.h"
#include "residuals/self_collision.h"

namespace wavefit::core {
namespace {

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

bool Contains(const std::string& text, const char* word) { return text.find(word) != std::string::npos; }

const residuals::FootContactTerm* FindContactTerm(const FitOptions& options) {
  for (const auto& term : options.terms) {
    if (const auto* contact = dynamic_cast<const residuals::FootContactTerm*>(term.get())) return contact;
  }
  return nullptr;
}

// The feet, stances, up and ground the first fit worked with, so that the robot stands where
// the performer stood and when.
FirstStageContacts ResolveFirstStageContacts(const kinematics::Model& scaled,
                                             const Observations& observations,
                                             const FitOptions& first_options,
                                             const FitResult& first,
                                             const Eigen::MatrixXd& q1) {
  FirstStageContacts contacts;
  const residuals::FootContactTerm* term = FindContactTerm(first_options);
  contacts.had_term = term != nullptr;
  if (term != nullptr) contacts.options = term->options();
  if (contacts.options.up.squaredNorm() > 0) {
    contacts.up = contacts.options.up.normalized();
  } else {
    std::vector<Eigen::Matrix3d> R_WR;
    for (int k = 0; k < q1.rows(); ++k) R_WR.push_back(kinematics::ExpSO3(q1.row(k).head<3>().transpose()));
    contacts.up = residuals::WorldUp(R_WR);
  }
  std::string error;
  if (!residuals::ResolveFootContact(scaled, observations, contacts.options, contacts.up, &contacts.feet,
                                     &contacts.ground_velocity, &contacts.stances, &error)) {
    contacts.feet.clear();
    contacts.stances.clear();
    contacts.warning = error;
  }
  const auto ground = first.term_parameters.find("foot_contact/ground_m");
  if (ground != first.term_parameters.end() && !ground->second.empty()) {
    contacts.ground_m = ground->second[0];
  } else if (!contacts.feet.empty()) {
    std::vector<std::vector<Eigen::Isometry3d>> X_WB(q1.rows());
    kinematics::ModelData data(scaled);
    for (int k = 0; k < q1.rows(); ++k) {
      kinematics::ForwardKinematics(scaled, q1.row(k).transpose(), &data);
      X_WB[k] = data.X_WB;
    }
    const double height = residuals::EstimateGroundHeight(
        contacts.feet, contacts.stances, [&](int frame, int body) { return X_WB[frame][body]; }, contacts.up);
    if (std::isfinite(height)) contacts.ground_m = height;
  }
  return contacts;
}

Eigen::VectorXd TrackingWeights(const kinematics::Model& robot, const RobotStageOptions& options) {
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(robot.num_dofs());
  for (int dof = 6; dof < robot.num_dofs(); ++dof) {
    const std::string group = JointGroup(robot.dof_names()[dof]);
    weights[dof] = group == "legs"    ? options.leg_weight
                   : group == "waist" ? options.waist_weight
                   : group == "arms"  ? options.arm_weight
                                      : options.other_weight;
  }
  return weights;
}

// The first fit's terms for the robot: contact on the first fit's stances with the ground at
// z = 0 of the robot's world, collisions of the robot's own shapes; the limit terms as they were
// (they read the limits of the model they are solved on).
std::vector<std::shared_ptr<const residuals::ResidualTerm>> RobotTerms(const FitOptions& first_options,
                                                                       const FirstStageContacts& contacts,
                                                                       const RobotTargets& targets,
                                                                       const std::vector<double>& times) {
  std::vector<std::shared_ptr<const residuals::ResidualTerm>> terms;
  for (const auto& term : first_options.terms) {
    if (dynamic_cast<const residuals::FootContactTerm*>(term.get()) != nullptr) continue;
    if (const auto* collision = dynamic_cast<const residuals::SelfCollisionTerm*>(term.get())) {
      terms.push_back(std::make_shared<residuals::SelfCollisionTerm>(collision->options(), collision->urdf_path()));
      continue;
    }
    terms.push_back(term);
  }
  if (contacts.feet.empty()) return terms;
  residuals::FootContactOptions contact = contacts.options;
  contact.foot_links.clear();
  contact.schedule.clear();
  for (size_t f = 0; f < contacts.feet.size(); ++f) {
    contact.foot_links.push_back(contacts.feet[f].link);
    for (const residuals::StanceInterval& stance : contacts.stances[f]) {
      contact.schedule.push_back({contacts.feet[f].link, times[stance.first], times[stance.last]});
    }
  }
  contact.use_schedule = true;
  contact.ground_height = 0;
  contact.up = Eigen::Vector3d::UnitZ();
  contact.estimate_ground_velocity = false;
  contact.ground_velocity = targets.leg_ratio * (targets.X_NW.linear() * contacts.ground_velocity);
  terms.push_back(std::make_shared<residuals::FootContactTerm>(contact));
  return terms;
}

struct WindowSolve {
  std::shared_ptr<const Trajectory> trajectory;
  SolveSummary summary;
  int functions = 0;
  std::map<std::string, std::vector<double>> parameters;
};

// One window of the first fit (its basis and time span) solved for the robot.
bool SolveWindow(const RobotStageResult& stage,
                 const BasisTrajectory& window,
                 const RobotStageOptions& options,
                 WindowSolve* solve,
                 std::string* error) {
  const std::vector<double>& times = stage.targets.keypoints.times;
  int first = 0, last = static_cast<int>(times.size()) - 1;
  while (first < last && times[first] < window.start_time() - 1e-9) ++first;
  while (last > first && times[last] > window.end_time() + 1e-9) --last;
  if (last - first < 1) return *error = "robot stage: a window of the first fit holds fewer than 2 frames", false;
  const Observations keypoints = SliceObservations(stage.targets.keypoints, first, last);
  const Eigen::MatrixXd q = stage.targets.q.middleRows(first, last - first + 1);
  const Eigen::MatrixXd start = InitialCoefficients(stage.robot, window.basis(), keypoints.NormalisedTimes(), q);

  residuals::JointTrackingOptions tracking;
  tracking.targets = q;
  tracking.weights = TrackingWeights(stage.robot, options);
  if (!tracking.IsValid(error)) return *error = "robot stage: joint tracking: " + *error, false;
  const residuals::JointTrackingTerm tracking_term(tracking);

  const FitOptions& fit = stage.options;
  BasisProblemOptions problem_options;
  problem_options.block_layout = fit.solver.block_layout;
  problem_options.compress_frames = fit.solver.compress_frames;
  problem_options.lift_complete_levels = fit.basis.lift_complete_levels;
  problem_options.num_threads = fit.solver.num_threads;
  residuals::TermParameters parameters;
  BasisProblem problem(stage.robot, keypoints, window.basis(), start, problem_options, &parameters);
  problem.AddObservations();
  problem.AddSmoothnessPrior(fit.prior.order, fit.prior.lambda);
  problem.AddSmoothnessPrior(1, fit.prior.velocity_lambda);
  problem.AddTerm(tracking_term);
  for (const auto& term : fit.terms) problem.AddTerm(*term);
  ceres::Solver::Options solver = fit.solver.ceres;
  solver.max_num_iterations = options.max_iterations;
  problem.Solve(solver, &solve->summary);
  solve->trajectory = std::make_shared<BasisTrajectory>(problem.trajectory());
  solve->functions = window.basis().num_active();
  solve->parameters = parameters.values();
  return true;
}

}  // namespace

bool ParseRobotStageMode(const std::string& text, RobotStageMode* mode) {
  if (text == "auto") *mode = RobotStageMode::kAuto;
  else if (text == "on") *mode = RobotStageMode::kOn;
  else if (text == "off") *mode = RobotStageMode::kOff;
  else return false;
  return true;
}

std::string RobotStageModeName(RobotStageMode mode) {
  return mode == RobotStageMode::kAuto ? "auto" : mode == RobotStageMode::kOn ? "on" : "off";
}

bool RobotStageOptions::IsValid(std::string* error) const {
  for (double weight : {keypoint_weight, leg_weight, waist_weight, arm_weight, other_weight}) {
    if (!(weight >= 0) || !std::isfinite(weight)) return *error = "robot stage weights must be >= 0", false;
  }
  if (max_iterations < 1) return *error = "robot_iterations must be >= 1", false;
  return true;
}

bool RobotStageApplies(const RobotStageOptions& options, const ModelFiles& files) {
  if (options.mode == RobotStageMode::kOff) return false;
  return options.mode == RobotStageMode::kOn || !files.link_scales.empty() || files.scale != 1.0;
}

std::string JointGroup(const std::string& name) {
  if (Contains(name, "hip") || Contains(name, "knee") || Contains(name, "ankle") || Contains(name, "leg")) return "legs";
  if (Contains(name, "waist") || Contains(name, "torso") || Contains(name, "spine") || Contains(name, "trunk")) {
    return "waist";
  }
  if (Contains(name, "shoulder") || Contains(name, "elbow") || Contains(name, "wrist") || Contains(name, "arm") ||
      Contains(name, "hand")) {
    return "arms";
  }
  return "other";
}

RobotFidelity MeasureFidelity(const kinematics::Model& robot,
                              const Eigen::MatrixXd& first_q,
                              const Eigen::MatrixXd& second_q,
                              const Observations& keypoints) {
  RobotFidelity fidelity;
  std::vector<std::string> groups = {"legs", "waist", "arms", "other", "overall"};
  for (const std::string& group : groups) {
    double sum = 0;
    long count = 0;
    for (int dof = 6; dof < robot.num_dofs(); ++dof) {
      if (group != "overall" && JointGroup(robot.dof_names()[dof]) != group) continue;
      sum += (second_q.col(dof) - first_q.col(dof)).squaredNorm();
      count += second_q.rows();
    }
    if (count > 0) fidelity.joint_rms_deg.emplace_back(group, std::sqrt(sum / count) * 180 / M_PI);
  }
  std::vector<Eigen::Vector3d> p_WM;
  double sum = 0;
  const int frames = std::min<int>(keypoints.num_frames(), second_q.rows());
  for (int k = 0; k < frames; ++k) {
    kinematics::MarkerPositions(robot, second_q.row(k).transpose(), &p_WM);
    for (int i = keypoints.frame_begin[k]; i < keypoints.frame_begin[k + 1]; ++i) {
      const residuals::Observation& o = keypoints.list[i];
      const double d = (p_WM[o.marker] - o.y_W).norm();
      sum += d * d;
      fidelity.keypoint_max_cm = std::max(fidelity.keypoint_max_cm, 100 * d);
    }
  }
  const double n = frames > 0 ? keypoints.frame_begin[frames] : 0;
  fidelity.keypoint_rms_cm = n > 0 ? 100 * std::sqrt(sum / n) : 0;
  return fidelity;
}

bool RunRobotStage(const ModelFiles& files,
                   const kinematics::Model& scaled,
                   const Observations& observations,
                   const FitOptions& first_options,
                   const FitResult& first,
                   const RobotStageOptions& options,
                   RobotStageResult* result,
                   std::string* error) {
  const double cpu_start = CpuSeconds();
  const auto wall_start = std::chrono::steady_clock::now();
  result->first_stage_cpu_seconds = cpu_start;
  std::vector<const BasisTrajectory*> windows;
  std::vector<std::pair<double, double>> blends;
  if (const auto* basis = dynamic_cast<const BasisTrajectory*>(first.trajectory.get())) {
    windows.push_back(basis);
  } else if (const auto* blended = dynamic_cast<const BlendedTrajectory*>(first.trajectory.get())) {
    blends = blended->blends();
    for (const auto& window : blended->windows()) windows.push_back(dynamic_cast<const BasisTrajectory*>(window.get()));
  }
  for (const BasisTrajectory* window : windows) {
    if (window == nullptr) windows.clear();
  }
  if (windows.empty()) {
    return *error = "the robot stage solves in the first fit's basis: it needs --method=wavelet or bspline", false;
  }
  if (!LoadUnscaledRobot(files, options.keypoint_weight, &result->robot, error)) return false;
  if (result->robot.num_dofs() != scaled.num_dofs()) return *error = "robot stage: the unscaled robot differs", false;
  const Eigen::MatrixXd q1 = first.trajectory->Evaluate(observations.times, 0);
  result->contacts = ResolveFirstStageContacts(scaled, observations, first_options, first, q1);
  result->targets = MakeRobotTargets(scaled, result->robot, q1, observations.times, observations.rate,
                                     result->contacts, options.start_at_origin);
  result->options = first_options;
  result->options.terms = RobotTerms(first_options, result->contacts, result->targets, observations.times);
  result->options.on_round = nullptr;

  std::vector<std::shared_ptr<const Trajectory>> solved;
  FitResult& fit = result->fit;
  for (const BasisTrajectory* window : windows) {
    WindowSolve solve;
    if (!SolveWindow(*result, *window, options, &solve, error)) return false;
    solved.push_back(solve.trajectory);
    RoundSummary round;
    round.round = static_cast<int>(fit.rounds.size());
    round.functions_per_level = {solve.functions};
    round.num_functions = solve.functions;
    round.cost = solve.summary.cost;
    round.seconds = solve.summary.seconds;
    round.iterations = solve.summary.iterations;
    round.termination = solve.summary.termination;
    fit.rounds.push_back(round);
    fit.iterations += solve.summary.iterations;
    fit.solver_seconds += solve.summary.seconds;
    fit.final_cost += solve.summary.cost;
    fit.termination = solve.summary.termination;
    for (const auto& [name, values] : solve.parameters) fit.term_parameters[name] = values;
  }
  fit.trajectory = solved.size() == 1 ? solved.front()
                                      : std::make_shared<BlendedTrajectory>(solved, blends);
  fit.best_round = static_cast<int>(fit.rounds.size()) - 1;
  fit.tolerance_m = first.tolerance_m;
  fit.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result->fidelity = MeasureFidelity(result->robot, q1, fit.trajectory->Evaluate(observations.times, 0),
                                     result->targets.keypoints);
  result->cpu_seconds = CpuSeconds() - cpu_start;
  return true;
}

}  // namespace wavefit::core
