#pragma once

// Flags shared by several subcommands. A command lists the ones it reads in
// Command::shared_flags; flags used by one command only are defined in that command's file.

#include <gflags/gflags.h>

DECLARE_string(markers);      // Marker file: .c3d or .trc.
DECLARE_string(model);        // Kinematic model: .urdf.
DECLARE_string(markerset);    // Marker set CSV: marker,link,x,y,z[,weight].
DECLARE_string(out);          // Output file or directory.
DECLARE_double(scale);        // Uniform performer scale.
DECLARE_string(link_scales);  // Per-link scale CSV: link,scale.
DECLARE_string(marker_map);   // file_label,model_marker renaming CSV.
DECLARE_double(start);        // Start of the time window, s.
DECLARE_double(end);          // End of the time window, s (negative: to the end).
DECLARE_int32(seed);          // Random seed.
DECLARE_int32(degree);        // B-spline degree (basis, fit).
DECLARE_int32(level);         // Resolution level (basis; fit --method=bspline).

#include <map>
#include <string>
#include <vector>

#include "core/fit/observations.h"
#include "core/pipeline/fit_request.h"
#include "kinematics/model.h"

namespace wavefit::tools {

/// The option table's default and help of option `name` (core/pipeline/option_table.h), for a
/// flag defined with DEFINE_*: the fit request's options shared with other commands.
std::string TableDefault(const char* name);
double TableDouble(const char* name);
int TableInt(const char* name);
bool TableBool(const char* name);
const char* TableHelp(const char* name);

/// Registers a gflags flag for each option of the table not already defined, owned by `file`
/// (the command's __FILE__).
void RegisterOptionFlags(const char* file);

/// The names of every option of the table.
std::vector<std::string> OptionFlagNames();

/// Sets in `request` each option whose flag was given (on the command line or in a flag file);
/// the others keep the request's defaults. @returns false with a one-line error naming the flag.
bool FitRequestFromFlags(core::FitRequest* request, std::string* error);

/// The model the shared flags describe: --model (URDF), then --scale and --link_scales, then
/// --markerset (required when `require_markerset`, else optional). Ignored URDF content is
/// printed as "wavefit COMMAND: warning: ..." lines. @returns false with a one-line error
/// naming the file or flag.
/// With `links_only` non-null, marker-set rows without an offset are accepted and named there
/// (core::LoadMarkerSet). With `stiffness` non-null, the marker set's stiffness column is entered
/// there by marker name (core::LoadMarkerSet).
bool LoadModelFromFlags(const std::string& command,
                        bool require_markerset,
                        kinematics::Model* model,
                        std::string* error,
                        std::vector<std::string>* links_only = nullptr,
                        std::map<std::string, double>* stiffness = nullptr);

/// The observations of capture `path` (.c3d/.trc) in [start, end] s (end < 0: to the end), its
/// labels renamed with --marker_map (core::LoadObservations). The unmatched labels and missing
/// markers are printed as "wavefit COMMAND: ..." lines on stderr. @returns false with a one-line
/// error naming the file or field.
bool LoadObservationsFromFlags(const std::string& command,
                               const std::string& path,
                               double start,
                               double end,
                               const kinematics::Model& model,
                               core::Observations* observations,
                               std::string* error);

}  // namespace wavefit::tools
