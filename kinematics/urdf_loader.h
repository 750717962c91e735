#pragma once

// Loading a kinematics::Model from URDF (through urdfdom). The root link is the floating base;
// revolute, continuous and prismatic joints become DOFs; fixed joints are merged into their
// parent body (their links' frames, masses and markers re-expressed there). Extra elements
// (<gazebo>, <mujoco>, Drake <frame>, <transmission>, <sensor>) are ignored.

#include <string>
#include <vector>

#include "kinematics/model.h"

namespace wavefit::kinematics {

struct UrdfOptions {
  /// What to do with <mimic> on a movable joint (the model has no coupled DOFs).
  enum class Mimic {
    kError,        ///< Refuse the file.
    kIndependent,  ///< Keep the joint as an independent DOF and warn.
  };
  Mimic mimic = Mimic::kError;
  /// When the root link has exactly one child joint and it is "floating" (a "world" link bolted
  /// to the pelvis by a 6-DOF joint), drop the root link and use the child as the floating base,
  /// with a warning. Otherwise floating joints are an error.
  bool drop_floating_root_joint = true;

  bool IsValid(std::string* /*error*/) const { return true; }
};

/// Loads `path` into `*model` (replacing its contents). Ignored content (mimic on fixed joints,
/// a dropped floating root joint, revolute joints with an empty range) is reported in
/// `warnings` (may be null), one line each, naming the file.
/// @returns false with a one-line `error` "PATH: ..." (file unreadable, XML syntax with its line,
/// invalid URDF as urdfdom reports it, floating or planar joint, mimic on a movable joint, zero
/// axis, lower > upper); `*model` is then unspecified.
bool LoadUrdf(const std::string& path,
              const UrdfOptions& options,
              Model* model,
              std::string* error,
              std::vector<std::string>* warnings);

/// LoadUrdf with default options, warnings dropped.
bool LoadUrdf(const std::string& path, Model* model, std::string* error);

/// Loads URDF text; `source_name` stands for the file name in messages.
bool LoadUrdfString(const std::string& xml,
                    const std::string& source_name,
                    const UrdfOptions& options,
                    Model* model,
                    std::string* error,
                    std::vector<std::string>* warnings);

}  // namespace wavefit::kinematics
