#include "core/setup/calibration.h"

#include "core/fit/frame_ik.h"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/fit/model_files.h"
#include "core/io/atomic_file.h"
#include "core/setup/scale_check.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/scaling.h"
#include "residuals/calibrated_marker_residual.h"

namespace wavefit::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The name with its side token (l, r, left, right between underscores, any case) replaced by
// "<side>", or "" when it has none.
std::string SideFreeKey(const std::string& name) {
  std::vector<std::string> tokens;
  std::string token;
  std::istringstream in(name);
  while (std::getline(in, token, '_')) tokens.push_back(token);
  bool found = false;
  for (std::string& t : tokens) {
    std::string lower = t;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    if (!found && (lower == "l" || lower == "r" || lower == "left" || lower == "right")) {
      t = "<side>";
      found = true;
    }
  }
  if (!found) return "";
  std::string key;
  for (size_t i = 0; i < tokens.size(); ++i) key += (i ? "_" : "") + tokens[i];
  return key;
}

// Scale groups: joints with an offset from their parent body's origin, symmetric pairs merged.
std::vector<ScaleGroup> MakeGroups(const kinematics::Model& model, bool symmetric) {
  std::vector<ScaleGroup> groups;
  std::map<std::string, int> by_key;
  for (int j = 0; j < model.num_joints(); ++j) {
    const double length = model.joint(j).X_PC.translation().norm();
    if (!(length > 1e-6)) continue;
    const std::string key = symmetric ? SideFreeKey(model.joint(j).name) : "";
    auto it = key.empty() ? by_key.end() : by_key.find(key);
    if (it != by_key.end()) {
      ScaleGroup& group = groups[it->second];
      group.name += "+" + model.joint(j).name;
      group.joints.push_back(j);
      group.length_before_m = std::hypot(group.length_before_m, length);
      continue;
    }
    if (!key.empty()) by_key[key] = static_cast<int>(groups.size());
    ScaleGroup group;
    group.name = model.joint(j).name;
    group.joints = {j};
    group.length_before_m = length;
    groups.push_back(group);
  }
  return groups;
}

// Per-frame RMS of the given poses and geometry over `obs` (frames without observations: 0).
void MarkerErrors(const kinematics::Model& model,
                  const Observations& obs,
                  const std::vector<Eigen::VectorXd>& poses,
                  double* rms,
                  double* mean_frame_rms,
                  std::vector<double>* marker_rms) {
  std::vector<Eigen::Vector3d> p_WM;
  double total = 0;
  int count = 0, frames = 0;
  double frame_sum = 0;
  std::vector<double> sum(model.num_markers(), 0.0);
  std::vector<int> n(model.num_markers(), 0);
  for (int k = 0; k < obs.num_frames(); ++k) {
    const int begin = obs.frame_begin[k], end = obs.frame_begin[k + 1];
    if (begin == end) continue;
    kinematics::MarkerPositions(model, poses[k], &p_WM);
    double frame_total = 0;
    for (int i = begin; i < end; ++i) {
      const Observation& o = obs.list[i];
      const double e2 = (p_WM[o.marker] - o.y_W).squaredNorm();
      frame_total += e2;
      sum[o.marker] += e2;
      n[o.marker]++;
    }
    total += frame_total;
    count += end - begin;
    frame_sum += std::sqrt(frame_total / (end - begin));
    ++frames;
  }
  *rms = count > 0 ? std::sqrt(total / count) : 0;
  *mean_frame_rms = frames > 0 ? frame_sum / frames : 0;
  marker_rms->assign(model.num_markers(), kNaN);
  for (int j = 0; j < model.num_markers(); ++j) {
    if (n[j] > 0) (*marker_rms)[j] = std::sqrt(sum[j] / n[j]);
  }
}

// Frames of `observations` with at least 3 markers, evenly thinned to max_frames (indices).
std::vector<int> CalibrationFrames(const Observations& observations, int max_frames) {
  std::vector<int> candidates, frames;
  for (int k = 0; k < observations.num_frames(); ++k) {
    if (observations.frame_begin[k + 1] - observations.frame_begin[k] >= 3) candidates.push_back(k);
  }
  const int n = std::min<int>(max_frames, static_cast<int>(candidates.size()));
  for (int i = 0; i < n; ++i) {
    const size_t index =
        n == 1 ? 0 : static_cast<size_t>(std::llround(static_cast<double>(i) * (candidates.size() - 1) / (n - 1)));
    frames.push_back(candidates[index]);
  }
  return frames;
}

// The given frames of `observations` as their own observations, frame numbers from 0.
Observations SubsetOfFrames(const Observations& observations, const std::vector<int>& frames) {
  Observations sub;
  sub.rate = observations.rate;
  sub.num_model_markers = observations.num_model_markers;
  sub.frame_begin.push_back(0);
  for (int k : frames) {
    sub.times.push_back(observations.times[k]);
    for (int i = observations.frame_begin[k]; i < observations.frame_begin[k + 1]; ++i) {
      Observation o = observations.list[i];
      o.frame = static_cast<int>(sub.times.size()) - 1;
      sub.list.push_back(o);
    }
    sub.frame_begin.push_back(static_cast<int>(sub.list.size()));
  }
  return sub;
}

// One frame of a standing trial: each marker at its mean over `sub` in the frame of the base at
// `poses` (a standing subject may still sway or step), placed with the base pose of the middle
// frame, and that frame's pose.
void AverageStandingFrame(const kinematics::Model& model,
                          const Observations& sub,
                          const std::vector<Eigen::VectorXd>& poses,
                          Observations* one,
                          Eigen::VectorXd* pose) {
  const int num_frames = sub.num_frames();
  std::vector<Eigen::Vector3d> sum(model.num_markers(), Eigen::Vector3d::Zero());
  std::vector<int> count(model.num_markers(), 0);
  std::vector<Eigen::Isometry3d> X_WR(num_frames);
  for (int k = 0; k < num_frames; ++k) {
    X_WR[k] = kinematics::BasePose(poses[k].head<3>(), poses[k].segment<3>(3));
  }
  for (const Observation& o : sub.list) {
    sum[o.marker] += X_WR[o.frame].inverse() * o.y_W;
    count[o.marker]++;
  }
  *one = Observations();
  one->rate = sub.rate;
  one->num_model_markers = sub.num_model_markers;
  one->times = {sub.times[num_frames / 2]};
  one->frame_begin = {0};
  for (int j = 0; j < model.num_markers(); ++j) {
    if (count[j] == 0) continue;
    Observation o;
    o.frame = 0;
    o.marker = j;
    o.y_W = X_WR[num_frames / 2] * (sum[j] / count[j]);
    one->list.push_back(o);
  }
  one->frame_begin.push_back(static_cast<int>(one->list.size()));
  *pose = poses[num_frames / 2];
}

// Per joint, the range of its middle 90 % of `poses`; of those, the 90th percentile (rad).
double JointRange(const kinematics::Model& model, const std::vector<Eigen::VectorXd>& poses) {
  std::vector<double> ranges;
  for (int dof = 6; dof < model.num_dofs(); ++dof) {
    std::vector<double> values;
    for (const Eigen::VectorXd& q : poses) values.push_back(q[dof]);
    std::sort(values.begin(), values.end());
    const size_t low = values.size() / 20, high = values.size() - 1 - values.size() / 20;
    ranges.push_back(values[high] - values[low]);
  }
  if (ranges.empty()) return 0;
  std::sort(ranges.begin(), ranges.end());
  return ranges[std::min(ranges.size() - 1, ranges.size() * 9 / 10)];
}

bool CheckObservations(const kinematics::Model& model,
                       const Observations& observations,
                       const std::string& what,
                       std::string* error) {
  if (observations.num_model_markers != model.num_markers() ||
      static_cast<int>(observations.frame_begin.size()) != observations.num_frames() + 1) {
    *error = what + " observations do not belong to this model's marker set";
    return false;
  }
  for (const Observation& o : observations.list) {
    if (o.marker < 0 || o.marker >= model.num_markers() || !o.y_W.allFinite()) {
      *error = what + " observations hold a bad marker index or a non-finite position";
      return false;
    }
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

  // Start: per-frame IK with the model as given.
  std::vector<Eigen::VectorXd> poses(num_frames);
  {
    FrameIkResult ik;
    if (!SolveFrameIk(model, sub, options.ik, &ik, error)) return false;
    for (int k = 0; k < num_frames; ++k) poses[k] = ik.poses.row(k).transpose();
  }
  // Per joint, the range of its middle 90 % of frames; the joint range is the 90th percentile of
  // those: IK noise on a weakly determined joint (a hand with one marker) does not make a static
  // trial move, while a range-of-motion trial of a few joints still counts as moving.
  result->joint_range_rad = JointRange(model, poses);
  result->static_trial = options.detect_static && num_frames > 1 &&
                         result->joint_range_rad < options.static_joint_range_rad;
  // A static trial's geometry starts from the body scales its marker distances give (as
  // OpenSim's Scale tool): bones and offsets of each body in proportion, the median ratio for a
  // body without a marker pair.
  kinematics::Model scaled;
  if (result->static_trial) {
    scaled = model;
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
    if (!kinematics::SetBodyScales(body_scales, &scaled, error)) return false;
  }
  const kinematics::Model& base = result->static_trial ? scaled : model;
  if (result->static_trial) {
    Observations one;
    Eigen::VectorXd pose;
    AverageStandingFrame(model, sub, poses, &one, &pose);
    poses = {pose};
    sub = std::move(one);
  }
  // The neutral trial: one averaged frame more, its pose held towards the standing pose below.
  int neutral_frame = -1;
  if (has_neutral) {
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
      char text[160];
      std::snprintf(text,
                    sizeof(text),
                    "the neutral trial moves (joint range %.1f deg, a standing trial stays under %.1f)",
                    range * 180 / M_PI,
                    options.static_joint_range_rad * 180 / M_PI);
      *error = text;
      return false;
    }
    Observations one;
    Eigen::VectorXd pose;
    AverageStandingFrame(base, neutral_sub, neutral_poses, &one, &pose);
    neutral_frame = sub.num_frames();
    // Frame times only order the frames here.
    sub.times.push_back(sub.times.back() + 1);
    for (Observation o : one.list) {
      o.frame = neutral_frame;
      sub.list.push_back(o);
    }
    sub.frame_begin.push_back(static_cast<int>(sub.list.size()));
    poses.push_back(pose);
  }
  const int num_solve_frames = static_cast<int>(poses.size());
  std::vector<double> marker_rms_before;
  MarkerErrors(base, sub, poses, &result->rms_before_m, &result->mean_frame_rms_before_m, &marker_rms_before);

  // The joint problem.
  result->groups = options.estimate_scales ? MakeGroups(base, options.symmetric_scales)
                                           : std::vector<ScaleGroup>();
  const int num_groups = static_cast<int>(result->groups.size());
  std::vector<int> group_of_joint(base.num_joints(), -1);
  for (int g = 0; g < num_groups; ++g) {
    for (int j : result->groups[g].joints) group_of_joint[j] = g;
  }
  std::vector<double> scales(std::max(num_groups, 1), 1.0);
  std::vector<Eigen::Vector3d> offsets(base.num_markers());
  for (int j = 0; j < base.num_markers(); ++j) offsets[j] = base.markers()[j].p_BM;
  std::vector<int> seen(base.num_markers(), 0);
  for (const Observation& o : sub.list) seen[o.marker]++;

  ceres::Problem problem;
  ceres::LossFunction* loss = MakeLossFunction(options.ik.loss);
  std::unique_ptr<ceres::LossFunction> unused_loss(loss);  // owned by the problem once used
  bool loss_used = false;
  for (const Observation& o : sub.list) {
    std::vector<double*> blocks = {poses[o.frame].data()};
    if (num_groups > 0) blocks.push_back(scales.data());
    blocks.push_back(offsets[o.marker].data());
    problem.AddResidualBlock(
        residuals::CalibratedMarkerResidual::Create(&base, group_of_joint, num_groups, o.marker, o.y_W)
            .release(),
        loss, blocks);
    loss_used = loss != nullptr;
  }
  if (loss_used) unused_loss.release();
  for (int k = 0; k < num_solve_frames; ++k) {
    double* q = poses[k].data();
    if (!problem.HasParameterBlock(q)) continue;
    for (int dof = 6; dof < base.num_dofs(); ++dof) {
      const auto& limits = base.dof_limits(dof);
      if (!limits.has_position) continue;
      q[dof] = std::clamp(q[dof], limits.lower, limits.upper);
      problem.SetParameterLowerBound(q, dof, limits.lower);
      problem.SetParameterUpperBound(q, dof, limits.upper);
    }
  }
  if (base.num_joints() > 0) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(base.num_joints(), base.num_dofs());
    Eigen::VectorXd standing = Eigen::VectorXd::Zero(base.num_dofs());
    for (int dof = 6; dof < base.num_dofs(); ++dof) {
      A(dof - 6, dof) = 1;
      const auto& limits = base.dof_limits(dof);
      if (limits.has_position) standing[dof] = std::clamp(0.0, limits.lower, limits.upper);
    }
    for (int k = 0; k < num_solve_frames; ++k) {
      const double stiffness = k == neutral_frame ? options.neutral_pose_stiffness : options.pose_stiffness;
      if (stiffness > 0 && problem.HasParameterBlock(poses[k].data())) {
        problem.AddResidualBlock(new ceres::NormalPrior(stiffness * A, standing), nullptr, poses[k].data());
      }
    }
  }
  for (int j = 0; j < base.num_markers(); ++j) {
    if (seen[j] == 0) continue;
    if (!options.estimate_offsets) {
      problem.SetParameterBlockConstant(offsets[j].data());
      continue;
    }
    double stiffness = base.markers()[j].stiffness >= 0 ? base.markers()[j].stiffness : options.offset_stiffness;
    if (result->static_trial) stiffness = std::max(stiffness, options.static_offset_stiffness);
    const double a = stiffness * base.markers()[j].weight * std::sqrt(static_cast<double>(seen[j]));
    if (a > 0) {
      problem.AddResidualBlock(
          new ceres::NormalPrior(a * Eigen::Matrix3d::Identity(), base.markers()[j].p_BM), nullptr,
          offsets[j].data());
    }
  }
  if (num_groups > 0) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(num_groups, num_groups);
    for (int g = 0; g < num_groups; ++g) {
      A(g, g) = options.scale_stiffness * std::sqrt(static_cast<double>(num_solve_frames)) *
                result->groups[g].length_before_m;
    }
    if (options.scale_stiffness > 0) {
      problem.AddResidualBlock(new ceres::NormalPrior(A, Eigen::VectorXd::Ones(num_groups)), nullptr,
                               scales.data());
    }
    for (int g = 0; g < num_groups; ++g) {
      problem.SetParameterLowerBound(scales.data(), g, options.min_scale);
      problem.SetParameterUpperBound(scales.data(), g, options.max_scale);
    }
  }

  // Schur complement on the poses: the geometry (3 per marker + groups) is the small reduced
  // system, dense.
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int k = 0; k < num_solve_frames; ++k) {
    if (problem.HasParameterBlock(poses[k].data())) ordering->AddElementToGroup(poses[k].data(), 0);
  }
  if (num_groups > 0) ordering->AddElementToGroup(scales.data(), 1);
  for (int j = 0; j < base.num_markers(); ++j) {
    if (seen[j] > 0) ordering->AddElementToGroup(offsets[j].data(), 1);
  }
  solver.linear_solver_ordering = ordering;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = options.num_threads;
  solver.function_tolerance = 1e-9;
  solver.gradient_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result->iterations = static_cast<int>(summary.iterations.size()) - 1;
  result->termination = ceres::TerminationTypeToString(summary.termination_type);

  // Results.
  // Joint offset factors relative to `model` (the static start's body scales included).
  result->joint_scales.assign(base.num_joints(), 1.0);
  for (int j = 0; j < base.num_joints(); ++j) {
    const double given = model.joint(j).X_PC.translation().norm();
    if (given > 1e-9) result->joint_scales[j] = base.joint(j).X_PC.translation().norm() / given;
  }
  for (int g = 0; g < num_groups; ++g) {
    ScaleGroup& group = result->groups[g];
    group.scale = scales[g];
    group.length_after_m = scales[g] * group.length_before_m;
    for (int j : group.joints) result->joint_scales[j] *= scales[g];
  }
  result->p_BM = offsets;
  kinematics::Model calibrated = model;
  if (!ApplyCalibration(*result, &calibrated, error)) return false;
  std::vector<double> marker_rms_after;
  MarkerErrors(calibrated, sub, poses, &result->rms_after_m, &result->mean_frame_rms_after_m, &marker_rms_after);
  for (int j = 0; j < base.num_markers(); ++j) {
    MarkerCalibration m;
    m.name = base.markers()[j].name;
    m.observations = seen[j];
    m.p_BM_before = model.markers()[j].p_BM;
    m.p_BM_after = offsets[j];
    m.change_m = (m.p_BM_after - m.p_BM_before).norm();
    m.rms_before_m = marker_rms_before[j];
    m.rms_after_m = marker_rms_after[j];
    result->markers.push_back(m);
  }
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
                          const CalibrationResult& result,
                          std::string* error) {
  if (!io::MakeDirectories(directory, error)) return false;
  if (!WriteScaledUrdf(calibrated, directory + "/model.urdf", error)) return false;
  std::ostringstream comment;
  comment << "Calibrated by wavefit on " << result.frames.size() << " frames: marker RMS "
          << result.rms_before_m * 1e3 << " -> " << result.rms_after_m * 1e3
          << " mm. Offsets in the frames of the bodies of model.urdf, metres.";
  if (!WriteMarkerSet(calibrated, directory + "/markerset.csv", comment.str(), error)) return false;
  return WriteCalibrationReport(directory + "/calibration.json", calibrated, result, error);
}

}  // namespace wavefit::core
