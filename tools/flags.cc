#include "tools/flags.h"

#include <cstdio>

#include "kinematics/marker_set.h"
#include "kinematics/scaling.h"
#include "kinematics/urdf_loader.h"

DEFINE_string(markers, "", "Marker file to read: a .c3d or .trc capture.");
DEFINE_string(model, "", "Kinematic model of the performer or robot: a URDF file.");
DEFINE_string(markerset, "", "Marker set CSV with header marker,link,x,y,z[,weight] (metres, link frame).");
DEFINE_string(out, "", "Output file or directory.");
DEFINE_double(scale, 1.0, "Uniform scale of the model to the performer (joint origins and marker offsets).");
DEFINE_string(link_scales, "", "Per-link scale CSV with header link,scale; scales that link's subtree.");
DEFINE_string(marker_map, "", "CSV with header file_label,model_marker renaming the capture's labels.");
DEFINE_double(start, 0.0, "Start of the time window to use, seconds from the first frame.");
DEFINE_double(end, -1.0, "End of the time window to use, seconds from the first frame (negative: to the end).");
DEFINE_int32(seed, 1, "Seed of the random number generator.");
DEFINE_int32(degree, 3, "Degree m of the B-splines, 1..5.");
DEFINE_int32(level, 5, "Resolution level j (V^j has 2^j + degree B-splines); for fit, the level of --method=bspline.");

namespace wavefit::tools {

bool LoadModelFromFlags(const std::string& command,
                        bool require_markerset,
                        kinematics::Model* model,
                        std::string* error) {
  if (FLAGS_model.empty()) {
    *error = "--model=FILE.urdf is required";
    return false;
  }
  if (require_markerset && FLAGS_markerset.empty()) {
    *error = "--markerset=FILE.csv is required";
    return false;
  }
  std::vector<std::string> warnings;
  if (!kinematics::LoadUrdf(FLAGS_model, kinematics::UrdfOptions(), model, error, &warnings)) return false;
  for (const std::string& warning : warnings) {
    std::fprintf(stderr, "wavefit %s: warning: %s\n", command.c_str(), warning.c_str());
  }
  if (!kinematics::ApplyScales(FLAGS_scale, FLAGS_link_scales, model, error)) {
    if (FLAGS_link_scales.empty()) *error = "--scale: " + *error;
    return false;
  }
  return FLAGS_markerset.empty() || kinematics::LoadMarkerSet(FLAGS_markerset, model, error);
}

}  // namespace wavefit::tools
