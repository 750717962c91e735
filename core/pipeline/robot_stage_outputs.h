#pragma once

// The robot stage (core/robot/robot_stage.h) as a step of the pipeline: run after the first fit's
// analyses when the request asks for it, and its outputs. With the stage, DIR/ holds the robot's
// motion (trajectory*.csv, coefficients.json, the exports, markers_fit.trc of its keypoints and
// report.json, whose "physics" is the robot's and whose "robot_stage" and "first_stage" sections
// give the fidelity, the cost and the first fit's physics), and DIR/first_stage/ the first fit's
// outputs under the same names.

#include <string>

#include "core/pipeline/fit_pipeline.h"

namespace wavefit::core {

/// Runs the stage when RobotStageApplies(request.robot, request.model_files), telling a summary
/// line. @returns false with a one-line error.
bool RunRobotStageIfAsked(const FitRequest& request,
                          const FitPipelineEvents& events,
                          FitPipelineResult* result,
                          std::string* error);

/// Writes DIR/first_stage/ (WritePipelineOutputs) and the robot's outputs into request.out.
/// @pre result->robot_stage_ran.
bool WriteRobotStageOutputs(const FitRequest& request, FitPipelineResult* result, std::string* error);

}  // namespace wavefit::core
