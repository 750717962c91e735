#include "tools/flags.h"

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
