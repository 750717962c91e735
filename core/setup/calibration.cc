#include "core/setup/calibration.h"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/fit/frame_ik.h"
#include "core/fit/model_files.h"
#include "core/io/atomic_file.h"
#include "core/io/printf_text.h"
#include "core/setup/internal/calibration_frames.h"
#include "core/setup/scale_check.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/scaling.h"
#include "residuals/calibrated_marker_residual.h"

namespace wavefit::core {
namespace {

using internal::AverageStandingFrame;
using internal::CalibrationFrames;
using internal::CheckObservations;
using internal::JointRange;
using internal::MakeGroups;
using internal::MarkerErrors;
using internal::SubsetOfFrames;

// The calibration frames' starting poses: per-frame IK with the model as given.
bool StartingPoses(const kinematics::Model& model,
                   const Observations& sub,
                   const FrameIkOptions& ik_options,
                   std::vector<Eigen::VectorXd>* poses,
                   std::string* error) {
  poses->resize(sub.num_frames());
  FrameIkResult ik;
  if (!SolveFrameIk(model, sub, ik_options, &ik, error)) return false;
  for (int k = 0; k < sub.num_frames(); ++k) (*poses)[k] = ik.poses.row(k).transpose();
  return true;
}

// A static trial's geometry starts from the body scales its marker distances give (as
// OpenSim's Scale tool): bones and offsets of each body in proportion, the median ratio for a
// body without a marker pair.
bool StaticStartModel(const kinematics::Model& model,
                      const Observations& sub,
                      const CalibrationOptions& options,
                      kinematics::Model* scaled,
                      std::string* error) {
  *scaled = model;
  const std::vector<SegmentScale> segments = CompareMarkerDistances(model, sub);
  std::vector<double> ratios;
  for (const SegmentScale& segment : segments) ratios.push_back(segment.ratio);
  double median = 1;
  if (!ratios.empty()) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    median = ratios[ratios.size() / 2];
  }
  std::vector<double> body_scales(model.num_bodies(), median);
  for (const SegmentScale& segment : segments) body_scales[model.FindBody(segment.body)] = segment.ratio;
  for (int b = 0; b < model.num_bodies(); ++b) {
    body_scales[b] = model.body_scales()[b] * std::clamp(body_scales[b], options.min_scale, options.max_scale);
  }
  return kinematics::SetBodyScales(body_scales, scaled, error);
}

// The neutral trial as one averaged frame more at the end of `sub`, its pose appended to `poses`
// (held towards the standing pose by AddPosePriors). Refused when the trial moves.
bool AddNeutralFrame(const kinematics::Model& base,
                     const Observations& neutral,
                     const CalibrationOptions& options,
                     Observations* sub,
                     std::vector<Eigen::VectorXd>* poses,
                     std::string* error) {
  const std::vector<int> frames = CalibrationFrames(neutral, options.max_frames);
  if (frames.empty()) {
    *error = "no neutral-trial frame has 3 visible markers";
    return false;
  }
  const Observations neutral_sub = SubsetOfFrames(neutral, frames);
  FrameIkResult ik;
  if (!SolveFrameIk(base, neutral_sub, options.ik, &ik, error)) return false;
  std::vector<Eigen::VectorXd> neutral_poses;
  for (int k = 0; k < neutral_sub.num_frames(); ++k) neutral_poses.push_back(ik.poses.row(k).transpose());
  const double range = JointRange(base, neutral_poses);
  if (neutral_sub.num_frames() > 1 && range >= options.static_joint_range_rad) {
    *error = io::PrintfText("the neutral trial moves (joint range %.1f deg, a standing trial stays under %.1f)",
                            range * 180 / M_PI, options.static_joint_range_rad * 180 / M_PI);
    return false;
  }
  Observations one;
  Eigen::VectorXd pose;
  AverageStandingFrame(base, neutral_sub, neutral_poses, &one, &pose);
  const int neutral_frame = sub->num_frames();
  // Frame times only order the frames here.
  sub->times.push_back(sub->times.back() + 1);
  for (Observation o : one.list) {
    o.frame = neutral_frame;
    sub->list.push_back(o);
  }
  sub->frame_begin.push_back(static_cast<int>(sub->list.size()));
  poses->push_back(pose);
  return true;
}

// The joint problem's geometry unknowns (the poses are the caller's) and the problem itself.
// Ceres orders the blocks of an elimination group by their addresses, so the solve works on one
// buffer holding every unknown in a fixed order (the poses, then the scales, then the offsets):
// the solution is then the same from run to run, whatever the heap did before.
struct JointProblem {
  const kinematics::Model* base = nullptr;
  int num_groups = 0;
  std::vector<int> group_of_joint;  // -1: not scaled
  std::vector<double> scales;       // per group; one unused value when there is none
  std::vector<Eigen::Vector3d> offsets;
  std::vector<int> seen;            // observations per marker
  int pose_size = 0;
  std::vector<double> unknowns;  // the poses, the scales, the offsets: Ceres' blocks
  std::unique_ptr<ceres::Problem> problem;

  double* pose(int k) { return unknowns.data() + static_cast<size_t>(k) * pose_size; }
  double* scale_block() { return unknowns.data() + unknowns.size() - 3 * offsets.size() - scales.size(); }
  double* offset(int j) { return unknowns.data() + unknowns.size() - 3 * (offsets.size() - j); }
};

void SetUpUnknowns(const kinematics::Model& base,
                   const Observations& sub,
                   const std::vector<ScaleGroup>& groups,
                   const std::vector<Eigen::VectorXd>& poses,
                   JointProblem* joint) {
  joint->base = &base;
  joint->num_groups = static_cast<int>(groups.size());
  joint->group_of_joint.assign(base.num_joints(), -1);
  for (int g = 0; g < joint->num_groups; ++g) {
    for (int j : groups[g].joints) joint->group_of_joint[j] = g;
  }
  joint->scales.assign(std::max(joint->num_groups, 1), 1.0);
  joint->offsets.resize(base.num_markers());
  for (int j = 0; j < base.num_markers(); ++j) joint->offsets[j] = base.markers()[j].p_BM;
  joint->seen.assign(base.num_markers(), 0);
  for (const Observation& o : sub.list) joint->seen[o.marker]++;
  joint->pose_size = base.num_dofs();
  joint->unknowns.clear();
  std::vector<double>& u = joint->unknowns;
  for (const Eigen::VectorXd& pose : poses) u.insert(u.end(), pose.data(), pose.data() + pose.size());
  u.insert(u.end(), joint->scales.begin(), joint->scales.end());
  for (const Eigen::Vector3d& offset : joint->offsets) u.insert(u.end(), offset.data(), offset.data() + 3);
}

// The solved unknowns back into the poses, scales and offsets.
void CopyUnknownsBack(JointProblem* joint, std::vector<Eigen::VectorXd>* poses) {
  for (size_t k = 0; k < poses->size(); ++k) {
    (*poses)[k] = Eigen::Map<const Eigen::VectorXd>(joint->pose(static_cast<int>(k)), joint->pose_size);
  }
  std::copy(joint->scale_block(), joint->scale_block() + joint->scales.size(), joint->scales.begin());
  for (size_t j = 0; j < joint->offsets.size(); ++j) joint->offsets[j] = Eigen::Vector3d(joint->offset(static_cast<int>(j)));
}

void AddMarkerResiduals(const Observations& sub, const RobustLossOptions& loss_options, JointProblem* joint) {
  joint->problem = std::make_unique<ceres::Problem>();
  ceres::LossFunction* loss = MakeLossFunction(loss_options);
  std::unique_ptr<ceres::LossFunction> unused_loss(loss);  // owned by the problem once used
  bool loss_used = false;
  for (const Observation& o : sub.list) {
    std::vector<double*> blocks = {joint->pose(o.frame)};
    if (joint->num_groups > 0) blocks.push_back(joint->scale_block());
    blocks.push_back(joint->offset(o.marker));
    joint->problem->AddResidualBlock(
        residuals::CalibratedMarkerResidual::Create(
            joint->base, joint->group_of_joint, joint->num_groups, o.marker, o.y_W)
            .release(),
        loss, blocks);
    loss_used = loss != nullptr;
  }
  if (loss_used) unused_loss.release();
}

// The poses within the joint limits (clamped there first, as Ceres wants a feasible start).
void BoundPoses(int num_poses, JointProblem* joint) {
  const kinematics::Model& base = *joint->base;
  for (int k = 0; k < num_poses; ++k) {
    double* q = joint->pose(k);
    if (!joint->problem->HasParameterBlock(q)) continue;
    for (int dof = 6; dof < base.num_dofs(); ++dof) {
      const auto& limits = base.dof_limits(dof);
      if (!limits.has_position) continue;
      q[dof] = std::clamp(q[dof], limits.lower, limits.upper);
      joint->problem->SetParameterLowerBound(q, dof, limits.lower);
      joint->problem->SetParameterUpperBound(q, dof, limits.upper);
    }
  }
}

// Each pose's joint DOFs towards the standing pose (0 clamped into the limits): the neutral
// frame's by neutral_pose_stiffness, the others by pose_stiffness.
void AddPosePriors(const CalibrationOptions& options,
                   int neutral_frame,
                   std::vector<Eigen::VectorXd>* poses,
                   JointProblem* joint) {
  const kinematics::Model& base = *joint->base;
  if (base.num_joints() == 0) return;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(base.num_joints(), base.num_dofs());
  Eigen::VectorXd standing = Eigen::VectorXd::Zero(base.num_dofs());
  for (int dof = 6; dof < base.num_dofs(); ++dof) {
    A(dof - 6, dof) = 1;
    const auto& limits = base.dof_limits(dof);
    if (limits.has_position) standing[dof] = std::clamp(0.0, limits.lower, limits.upper);
  }
  for (int k = 0; k < static_cast<int>(poses->size()); ++k) {
    const double stiffness = k == neutral_frame ? options.neutral_pose_stiffness : options.pose_stiffness;
    if (stiffness > 0 && joint->problem->HasParameterBlock(joint->pose(k))) {
      joint->problem->AddResidualBlock(new ceres::NormalPrior(stiffness * A, standing), nullptr, joint->pose(k));
    }
  }
}

// Each observed marker's offset towards where the model puts it, by k_j w_j sqrt(n_j) (see
// calibration.h), or held constant when offsets are not estimated.
void AddOffsetPriors(const CalibrationOptions& options, bool static_trial, JointProblem* joint) {
  const kinematics::Model& base = *joint->base;
  for (int j = 0; j < base.num_markers(); ++j) {
    if (joint->seen[j] == 0) continue;
    if (!options.estimate_offsets) {
      joint->problem->SetParameterBlockConstant(joint->offset(j));
      continue;
    }
    const auto given = options.marker_stiffness.find(base.markers()[j].name);
    double stiffness = given != options.marker_stiffness.end() ? given->second : options.offset_stiffness;
    if (static_trial) stiffness = std::max(stiffness, options.static_offset_stiffness);
    const double a = stiffness * base.markers()[j].weight * std::sqrt(static_cast<double>(joint->seen[j]));
    if (a > 0) {
      joint->problem->AddResidualBlock(
          new ceres::NormalPrior(a * Eigen::Matrix3d::Identity(), base.markers()[j].p_BM), nullptr,
          joint->offset(j));
    }
  }
}

// The scales towards 1 by c L_g sqrt(N) (see calibration.h), within [min_scale, max_scale].
void AddScalePriors(const CalibrationOptions& options,
                    const std::vector<ScaleGroup>& groups,
                    int num_solve_frames,
                    JointProblem* joint) {
  const int num_groups = joint->num_groups;
  if (num_groups == 0) return;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(num_groups, num_groups);
  for (int g = 0; g < num_groups; ++g) {
    A(g, g) = options.scale_stiffness * std::sqrt(static_cast<double>(num_solve_frames)) * groups[g].length_before_m;
  }
  if (options.scale_stiffness > 0) {
    joint->problem->AddResidualBlock(new ceres::NormalPrior(A, Eigen::VectorXd::Ones(num_groups)), nullptr,
                                    joint->scale_block());
  }
  for (int g = 0; g < num_groups; ++g) {
    joint->problem->SetParameterLowerBound(joint->scale_block(), g, options.min_scale);
    joint->problem->SetParameterUpperBound(joint->scale_block(), g, options.max_scale);
  }
}

void SolveJointProblem(const CalibrationOptions& options,
                       std::vector<Eigen::VectorXd>* poses,
                       JointProblem* joint,
                       CalibrationResult* result) {
  // Schur complement on the poses: the geometry (3 per marker + groups) is the small reduced
  // system, dense.
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int k = 0; k < static_cast<int>(poses->size()); ++k) {
    if (joint->problem->HasParameterBlock(joint->pose(k))) ordering->AddElementToGroup(joint->pose(k), 0);
  }
  if (joint->num_groups > 0) ordering->AddElementToGroup(joint->scale_block(), 1);
  for (int j = 0; j < joint->base->num_markers(); ++j) {
    if (joint->seen[j] > 0) ordering->AddElementToGroup(joint->offset(j), 1);
  }
  solver.linear_solver_ordering = ordering;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = options.num_threads;
  solver.function_tolerance = 1e-9;
  solver.gradient_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, joint->problem.get(), &summary);
  result->iterations = static_cast<int>(summary.iterations.size()) - 1;
  result->termination = ceres::TerminationTypeToString(summary.termination_type);
  CopyUnknownsBack(joint, poses);
}

// The solved geometry into `result`: joint offset factors relative to `model` (a static start's
// body scales included), the groups' scales, the marker offsets, and the errors after.
bool StoreSolution(const kinematics::Model& model,
                   const Observations& sub,
                   const std::vector<Eigen::VectorXd>& poses,
                   const JointProblem& joint,
                   const std::vector<double>& marker_rms_before,
                   CalibrationResult* result,
                   std::string* error) {
  const kinematics::Model& base = *joint.base;
  result->joint_scales.assign(base.num_joints(), 1.0);
  for (int j = 0; j < base.num_joints(); ++j) {
    const double given = model.joint(j).X_PC.translation().norm();
    if (given > 1e-9) result->joint_scales[j] = base.joint(j).X_PC.translation().norm() / given;
  }
  for (int g = 0; g < joint.num_groups; ++g) {
    ScaleGroup& group = result->groups[g];
    group.scale = joint.scales[g];
    group.length_after_m = joint.scales[g] * group.length_before_m;
    for (int j : group.joints) result->joint_scales[j] *= joint.scales[g];
  }
  result->p_BM = joint.offsets;
  kinematics::Model calibrated = model;
  if (!ApplyCalibration(*result, &calibrated, error)) return false;
  std::vector<double> marker_rms_after;
  MarkerErrors(calibrated, sub, poses, &result->rms_after_m, &result->mean_frame_rms_after_m, &marker_rms_after);
  for (int j = 0; j < base.num_markers(); ++j) {
    MarkerCalibration m;
    m.name = base.markers()[j].name;
    m.observations = joint.seen[j];
    m.p_BM_before = model.markers()[j].p_BM;
    m.p_BM_after = joint.offsets[j];
    m.change_m = (m.p_BM_after - m.p_BM_before).norm();
    m.rms_before_m = marker_rms_before[j];
    m.rms_after_m = marker_rms_after[j];
    result->markers.push_back(m);
  }
  return true;
}

}  // namespace

bool CalibrationOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    *error = message;
    return false;
  };
  if (max_frames < 1) return fail("max_frames must be >= 1, got " + std::to_string(max_frames));
  if (!(offset_stiffness >= 0) || !std::isfinite(offset_stiffness)) return fail("offset_stiffness must be >= 0");
  for (const auto& [name, k] : marker_stiffness) {
    if (!(k >= 0) || !std::isfinite(k)) return fail("marker_stiffness of marker '" + name + "' must be >= 0");
  }
  if (!(scale_stiffness >= 0) || !std::isfinite(scale_stiffness)) return fail("scale_stiffness must be >= 0");
  if (!(static_joint_range_rad > 0) || !std::isfinite(static_joint_range_rad)) {
    return fail("static_joint_range_rad must be > 0");
  }
  if (!(static_offset_stiffness >= 0) || !std::isfinite(static_offset_stiffness)) {
    return fail("static_offset_stiffness must be >= 0");
  }
  if (!(pose_stiffness >= 0) || !std::isfinite(pose_stiffness)) return fail("pose_stiffness must be >= 0");
  if (!(neutral_pose_stiffness >= 0) || !std::isfinite(neutral_pose_stiffness)) {
    return fail("neutral_pose_stiffness must be >= 0");
  }
  if (!(min_scale > 0 && min_scale <= 1 && max_scale >= 1 && std::isfinite(max_scale))) {
    return fail("scale bounds must satisfy 0 < min_scale <= 1 <= max_scale");
  }
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  if (!ik.IsValid(error)) return fail("ik." + *error);
  return true;
}

bool Calibrate(const kinematics::Model& model,
               const Observations& observations,
               const CalibrationOptions& options,
               CalibrationResult* result,
               std::string* error) {
  return Calibrate(model, observations, Observations(), options, result, error);
}

bool Calibrate(const kinematics::Model& model,
               const Observations& observations,
               const Observations& neutral,
               const CalibrationOptions& options,
               CalibrationResult* result,
               std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  if (!options.IsValid(error)) return false;
  if (!CheckObservations(model, observations, "calibration", error)) return false;
  const bool has_neutral = neutral.num_frames() > 0;
  if (has_neutral && !CheckObservations(model, neutral, "neutral-trial", error)) return false;
  *result = CalibrationResult();

  // Calibration frames: those with at least 3 markers, evenly thinned to max_frames.
  result->frames = CalibrationFrames(observations, options.max_frames);
  if (result->frames.empty()) {
    *error = "no calibration frame has 3 visible markers";
    return false;
  }
  const int num_frames = static_cast<int>(result->frames.size());
  Observations sub = SubsetOfFrames(observations, result->frames);
  result->observations = static_cast<int>(sub.list.size());
  std::vector<Eigen::VectorXd> poses;
  if (!StartingPoses(model, sub, options.ik, &poses, error)) return false;
  // Per joint, the range of its middle 90 % of frames; the joint range is the 90th percentile of
  // those: IK noise on a weakly determined joint (a hand with one marker) does not make a static
  // trial move, while a range-of-motion trial of a few joints still counts as moving.
  result->joint_range_rad = JointRange(model, poses);
  result->static_trial = options.detect_static && num_frames > 1 &&
                         result->joint_range_rad < options.static_joint_range_rad;
  kinematics::Model scaled;
  if (result->static_trial && !StaticStartModel(model, sub, options, &scaled, error)) return false;
  const kinematics::Model& base = result->static_trial ? scaled : model;
  if (result->static_trial) {
    Observations one;
    Eigen::VectorXd pose;
    AverageStandingFrame(model, sub, poses, &one, &pose);
    poses = {pose};
    sub = std::move(one);
  }
  const int neutral_frame = has_neutral ? sub.num_frames() : -1;
  if (has_neutral && !AddNeutralFrame(base, neutral, options, &sub, &poses, error)) return false;
  std::vector<double> marker_rms_before;
  MarkerErrors(base, sub, poses, &result->rms_before_m, &result->mean_frame_rms_before_m, &marker_rms_before);

  result->groups = options.estimate_scales ? MakeGroups(base, options.symmetric_scales)
                                           : std::vector<ScaleGroup>();
  JointProblem joint;
  SetUpUnknowns(base, sub, result->groups, poses, &joint);
  AddMarkerResiduals(sub, options.ik.loss, &joint);
  BoundPoses(static_cast<int>(poses.size()), &joint);
  AddPosePriors(options, neutral_frame, &poses, &joint);
  AddOffsetPriors(options, result->static_trial, &joint);
  AddScalePriors(options, result->groups, static_cast<int>(poses.size()), &joint);
  SolveJointProblem(options, &poses, &joint, result);
  if (!StoreSolution(model, sub, poses, joint, marker_rms_before, result, error)) return false;
  result->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

bool ApplyCalibration(const CalibrationResult& result, kinematics::Model* model, std::string* error) {
  kinematics::Model updated = *model;
  if (!kinematics::ScaleJointOffsets(result.joint_scales, &updated, error)) return false;
  if (!kinematics::SetMarkerOffsets(result.p_BM, &updated, error)) return false;
  *model = std::move(updated);
  return true;
}

bool WriteCalibrationReport(const std::string& path,
                            const kinematics::Model& calibrated,
                            const CalibrationResult& result,
                            std::string* error) {
  auto mm = [](double m) { return std::isfinite(m) ? nlohmann::json(m * 1e3) : nlohmann::json(nullptr); };
  nlohmann::json report;
  report["frames"] = result.frames.size();
  report["observations"] = result.observations;
  report["marker_rms_before_mm"] = mm(result.rms_before_m);
  report["marker_rms_after_mm"] = mm(result.rms_after_m);
  report["mean_frame_rms_before_mm"] = mm(result.mean_frame_rms_before_m);
  report["mean_frame_rms_after_mm"] = mm(result.mean_frame_rms_after_m);
  report["iterations"] = result.iterations;
  report["termination"] = result.termination;
  report["seconds"] = result.seconds;
  nlohmann::json groups = nlohmann::json::array();
  for (const ScaleGroup& group : result.groups) {
    nlohmann::json joints = nlohmann::json::array();
    for (int j : group.joints) joints.push_back(calibrated.joint(j).name);
    groups.push_back({{"name", group.name},
                      {"joints", joints},
                      {"scale", group.scale},
                      {"length_before_m", group.length_before_m},
                      {"length_after_m", group.length_after_m}});
  }
  report["scale_groups"] = groups;
  nlohmann::json markers = nlohmann::json::array();
  for (const MarkerCalibration& m : result.markers) {
    markers.push_back({{"name", m.name},
                       {"observations", m.observations},
                       {"offset_before_m", {m.p_BM_before.x(), m.p_BM_before.y(), m.p_BM_before.z()}},
                       {"offset_after_m", {m.p_BM_after.x(), m.p_BM_after.y(), m.p_BM_after.z()}},
                       {"change_mm", m.change_m * 1e3},
                       {"rms_before_mm", mm(m.rms_before_m)},
                       {"rms_after_mm", mm(m.rms_after_m)}});
  }
  report["markers"] = markers;
  return io::WriteFileAtomically(path, report.dump(2) + "\n", error);
}

bool WriteCalibratedModel(const std::string& directory,
                          const kinematics::Model& calibrated,
                          const std::map<std::string, double>& marker_stiffness,
                          const CalibrationResult& result,
                          std::string* error) {
  if (!io::MakeDirectories(directory, error)) return false;
  if (!WriteScaledUrdf(calibrated, directory + "/model.urdf", error)) return false;
  std::ostringstream comment;
  comment << "Calibrated by wavefit on " << result.frames.size() << " frames: marker RMS "
          << result.rms_before_m * 1e3 << " -> " << result.rms_after_m * 1e3
          << " mm. Offsets in the frames of the bodies of model.urdf, metres.";
  if (!WriteMarkerSet(calibrated, marker_stiffness, directory + "/markerset.csv", comment.str(), error)) return false;
  return WriteCalibrationReport(directory + "/calibration.json", calibrated, result, error);
}

}  // namespace wavefit::core
