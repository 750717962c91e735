#pragma once

// The robot's MJCF loaded with MuJoCo 2.2 after the pre-pass of tools/replay/mjcf_prepass.h.

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

namespace wavefit::replay {

struct MjModelDeleter {
  void operator()(mjModel* model) const { mj_deleteModel(model); }
};
struct MjDataDeleter {
  void operator()(mjData* data) const { mj_deleteData(data); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

struct RobotModel {
  MjModelPtr model;
  int floor_geom = -1;                ///< The first plane geom of the world body, or -1.
  std::vector<std::string> warnings;  ///< The pre-pass's lines, then MuJoCo's own warning if any.
};

/// Loads the MJCF at `path`, its contact list enlarged to at least 1000 contacts. @returns false
/// with a one-line error "PATH: message", the message MuJoCo's own (newlines folded) when MuJoCo
/// refuses the model.
bool LoadRobotModel(const std::string& path, RobotModel* robot, std::string* error);

/// Routes MuJoCo's warnings to stderr lines ("wavefit: MuJoCo warning: ...") instead of its
/// MUJOCO_LOG.TXT, and its internal errors (allocation failures) to one stderr line and exit
/// status 1. Process-wide: MuJoCo's handlers are global.
void InstallMujocoMessageHandlers();

/// A name for geom `geom`: its own, else "BODY geom N" (MuJoCo's geoms are often unnamed).
std::string GeomName(const mjModel* model, int geom);

}  // namespace wavefit::replay
