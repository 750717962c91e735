// wavefit replay: replays an exported motion (motion.npz) on the robot's own MuJoCo model and
// reports how it executes there (tools/replay/replay.h).

#include <gflags/gflags.h>

#include <cstdio>
#include <string>
#include <vector>

#include "tools/cli/command.h"
#include "tools/replay/motion.h"
#include "tools/replay/replay.h"
#include "tools/replay/replay_report.h"
#include "tools/replay/robot_model.h"

DEFINE_string(mjcf, "", "The robot's MuJoCo model (MJCF .xml).");
DEFINE_string(motion,
              "",
              "The motion to replay: motion.npz as `wavefit fit --export=mjlab_npz` writes it.");
DEFINE_string(json, "", "Also write the figures to this JSON file (atomically).");

namespace wavefit::tools {
namespace {

void Warn(const std::string& file, const std::string& message) {
  std::fprintf(stderr, "wavefit replay: warning: %s: %s\n", file.c_str(), message.c_str());
}

int RunReplay(const std::vector<std::string>& args) {
  const std::string kName = "replay";
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (FLAGS_mjcf.empty()) return Fail(kName, "--mjcf=ROBOT.xml is required");
  if (FLAGS_motion.empty()) return Fail(kName, "--motion=motion.npz is required");
  replay::InstallMujocoMessageHandlers();
  std::string error;
  replay::RobotModel robot;
  if (!replay::LoadRobotModel(FLAGS_mjcf, &robot, &error)) return Fail(kName, error);
  for (const std::string& warning : robot.warnings) Warn(FLAGS_mjcf, warning);
  replay::Motion motion;
  std::vector<std::string> warnings;
  if (!replay::ReadMotion(FLAGS_motion, &motion, &warnings, &error)) return Fail(kName, error);
  for (const std::string& warning : warnings) Warn(FLAGS_motion, warning);
  const replay::ReplayOptions options;
  replay::ReplayReport report;
  if (!replay::Replay(robot.model.get(), robot.floor_geom, motion, options, &report, &error)) {
    return Fail(kName, FLAGS_motion + ": on " + FLAGS_mjcf + ": " + error);
  }
  for (const std::string& warning : report.warnings) Warn(FLAGS_motion, warning);
  std::fputs(replay::ReplaySummary(report, options).c_str(), stdout);
  // The JSON keeps what the pre-pass changed in the model too: its figures depend on it.
  report.warnings.insert(report.warnings.begin(), robot.warnings.begin(), robot.warnings.end());
  if (!FLAGS_json.empty()) {
    if (!replay::WriteReplayJson(FLAGS_json, report, options, FLAGS_mjcf, FLAGS_motion, &error))
      return Fail(kName, error);
    std::printf("wrote %s\n", FLAGS_json.c_str());
  }
  return 0;
}

}  // namespace

WAVEFIT_REGISTER_COMMAND(
    replay,
    Command{"replay",
            "Replay an exported motion on the robot's MuJoCo model: FK agreement, floor, contacts, "
            "joint ranges.",
            "--mjcf=ROBOT.xml --motion=motion.npz [--json=OUT.json]",
            __FILE__,
            {},
            &RunReplay});

}  // namespace wavefit::tools
