#include "core/pipeline/robot_stage_outputs.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/analysis/data_quality.h"

namespace wavefit::core {
namespace {

nlohmann::json Vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json RobotStageJson(const FitRequest& request, const RobotStageResult& robot) {
  nlohmann::json joints = nlohmann::json::object();
  for (const auto& [group, rms] : robot.fidelity.joint_rms_deg) joints[group] = rms;
  const Eigen::Isometry3d& X = robot.targets.X_NW;
  nlohmann::json X_NW = nlohmann::json::array();
  for (int row = 0; row < 3; ++row) {
    X_NW.push_back({X.linear()(row, 0), X.linear()(row, 1), X.linear()(row, 2), X.translation()[row]});
  }
  nlohmann::json terms = nlohmann::json::array();
  for (const auto& term : robot.options.terms) terms.push_back(term->name());
  terms.push_back("joint_tracking");
  const double first_cpu = robot.first_stage_cpu_seconds;
  return {{"first_stage_directory", "first_stage"},
          {"observations", "keypoints: the robot's body origins at the first fit's joints, root path scaled"},
          {"world",
           {{"floor_z_m", 0.0},
            {"up", {0.0, 0.0, 1.0}},
            {"start_at_origin", request.robot.start_at_origin},
            {"capture_up", Vector(robot.contacts.up)},
            {"capture_ground_m", robot.contacts.ground_m},
            {"X_NW", X_NW}}},
          {"leg_ratio", robot.targets.leg_ratio},
          {"feet", robot.contacts.warning.empty() ? nlohmann::json("ok") : nlohmann::json(robot.contacts.warning)},
          {"terms", terms},
          {"joint_change_rms_deg", joints},
          {"keypoint_rms_cm", robot.fidelity.keypoint_rms_cm},
          {"keypoint_max_cm", robot.fidelity.keypoint_max_cm},
          {"cpu_seconds", robot.cpu_seconds},
          {"first_stage_cpu_seconds", first_cpu},
          {"cpu_ratio", first_cpu > 0 ? nlohmann::json(robot.cpu_seconds / first_cpu) : nlohmann::json(nullptr)},
          {"iterations", robot.fit.iterations},
          {"termination", robot.fit.termination}};
}

}  // namespace

bool RunRobotStageIfAsked(const FitRequest& request,
                          const FitPipelineEvents& events,
                          FitPipelineResult* result,
                          std::string* error) {
  if (!RobotStageApplies(request.robot, request.model_files)) return true;
  // The per-frame IK has no basis to re-solve in: the baseline stays the scaled model's, unless
  // the stage is asked for by name (then the error says why it cannot run).
  if (result->options.method == Method::kSequential && request.robot.mode == RobotStageMode::kAuto) {
    if (events.on_note) events.on_note("the robot stage needs a batch method: the per-frame IK's motion stays the scaled model's", NoteKind::kWarning);
    return true;
  }
  ModelFiles files = request.model_files;
  // A calibrated model is the performer's: the robot is the URDF the fit started from.
  if (!RunRobotStage(files, result->model, result->observations, result->options, result->fit, request.robot,
                     &result->robot, error)) {
    *error = "robot stage: " + *error;
    return false;
  }
  result->robot_stage_ran = true;
  if (!events.on_note) return true;
  const RobotStageResult& robot = result->robot;
  std::string groups;
  for (const auto& [group, rms] : robot.fidelity.joint_rms_deg) {
    char part[64];
    std::snprintf(part, sizeof(part), "%s%s %.1f", groups.empty() ? "" : ", ", group.c_str(), rms);
    groups += part;
  }
  char line[512];
  std::snprintf(line, sizeof(line),
                "robot stage: leg ratio %.3f, joint change RMS (deg) %s, keypoints %.1f cm RMS, %d iterations, "
                "%.1f CPU s (first stage %.1f)",
                robot.targets.leg_ratio, groups.c_str(), robot.fidelity.keypoint_rms_cm, robot.fit.iterations,
                robot.cpu_seconds, robot.first_stage_cpu_seconds);
  events.on_note(line, NoteKind::kProgress);
  if (!robot.contacts.warning.empty()) {
    events.on_note("robot stage: no feet: " + robot.contacts.warning, NoteKind::kWarning);
  }
  return true;
}

bool WriteRobotStageOutputs(const FitRequest& request, FitPipelineResult* result, std::string* error) {
  // The first fit's figures go beside the robot's own in its report.json.
  nlohmann::json first_stage = {{"directory", "first_stage"}};
  const auto keep_first = [&first_stage](nlohmann::json* report) {
    first_stage["model_file"] = report->value("model_file", "");
    for (const char* key : {"marker_rms_m", "max_error_m", "rms_jerk_rad_s3", "total_seconds", "physics", "limits"}) {
      if (report->contains(key)) first_stage[key] = (*report)[key];
    }
  };
  if (!WritePipelineOutputs(request, request.out + "/first_stage", result, error, keep_first)) return false;
  const RobotStageResult& robot = result->robot;
  // The analyses of the first fit (automatic lambda, self-check, uncertainty) describe the capture
  // fit: they stay in first_stage/report.json.
  FitRequest robot_request = request;
  robot_request.auto_lambda = false;
  robot_request.self_check = 0;
  robot_request.uncertainty = false;
  FitPipelineResult stage;
  stage.model = robot.robot;
  stage.observations = robot.targets.keypoints;
  stage.options = robot.options;
  stage.fit = robot.fit;
  stage.model_path = request.model_files.urdf;
  stage.data_quality = AnalyseDataQuality(stage.model, stage.observations,
                                          stage.fit.trajectory->Evaluate(stage.observations.times, 0));
  return WritePipelineOutputs(robot_request, request.out, &stage, error, [&](nlohmann::json* report) {
    (*report)["robot_stage"] = RobotStageJson(request, robot);
    (*report)["first_stage"] = first_stage;
  });
}

}  // namespace wavefit::core
