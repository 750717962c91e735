// The robot stage's options (core/robot/robot_stage.h): when it runs, the world frame of the
// robot's motion and the weights of its targets.

#include "core/pipeline/internal/option_builders.h"

namespace wavefit::core::internal {

std::vector<OptionSpec> RobotStageOptionsTable() {
  return {
      Choice<RobotStageMode>("robot_stage",
             "Re-solve the fit on the unscaled robot (floor at z = 0, the robot's own contacts, collisions and limits): "
             "auto (when --link_scales or --scale scale the model), on or off. The exports, trajectory files and "
             "report.json then describe the robot's motion, the scaled fit's are in DIR/first_stage/.",
             "robot.mode", [](FitRequest& r) -> RobotStageMode& { return r.robot.mode; }, ParseRobotStageMode,
             RobotStageModeName, "auto, on or off"),
      Bool("start_at_origin", "Robot stage: the first frame's root over the world's origin, facing +x.",
           "robot.start_at_origin", [](FitRequest& r) -> bool& { return r.robot.start_at_origin; }),
      Double("robot_keypoint_weight", "",
             "Robot stage: weight of each keypoint (a body origin of the robot at the first fit's joints) per frame, "
             "relative to a marker.",
             "robot.keypoint_weight", [](FitRequest& r) -> double& { return r.robot.keypoint_weight; }, 0),
      Double("robot_leg_weight", "1/rad^2",
             "Robot stage: weight of each leg joint's angle held to the first fit's, per frame (1: 1 rad weighs as "
             "1 m of a marker); low, so that the feet can find the floor.",
             "robot.leg_weight", [](FitRequest& r) -> double& { return r.robot.leg_weight; }, 0),
      Double("robot_waist_weight", "1/rad^2", "Robot stage: the same for the waist (torso) joints.",
             "robot.waist_weight", [](FitRequest& r) -> double& { return r.robot.waist_weight; }, 0),
      Double("robot_arm_weight", "1/rad^2", "Robot stage: the same for the arm joints.", "robot.arm_weight",
             [](FitRequest& r) -> double& { return r.robot.arm_weight; }, 0),
      Double("robot_other_weight", "1/rad^2", "Robot stage: the same for the other joints (head, ...).",
             "robot.other_weight", [](FitRequest& r) -> double& { return r.robot.other_weight; }, 0),
      Int("robot_iterations", "Robot stage: Ceres iterations of its one solve.", "robot.max_iterations",
          [](FitRequest& r) -> int& { return r.robot.max_iterations; }, 1),
  };
}

}  // namespace wavefit::core::internal
