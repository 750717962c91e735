#include "tools/cli/flags.h"

#include <cmath>
#include <cstring>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/fit/load_observations.h"
#include "core/fit/model_files.h"
#include "core/io/marker_matching.h"
#include "core/pipeline/option_table.h"

// The shared flags' help and defaults are the option table's (core/pipeline/option_table.h): the
// fit request's options, which the other commands read too.
DEFINE_string(markers, wavefit::tools::TableDefault("markers"), wavefit::tools::TableHelp("markers"));
DEFINE_string(model, wavefit::tools::TableDefault("model"), wavefit::tools::TableHelp("model"));
DEFINE_string(markerset, wavefit::tools::TableDefault("markerset"), wavefit::tools::TableHelp("markerset"));
DEFINE_string(out, wavefit::tools::TableDefault("out"), wavefit::tools::TableHelp("out"));
DEFINE_double(scale, wavefit::tools::TableDouble("scale"), wavefit::tools::TableHelp("scale"));
DEFINE_string(link_scales, wavefit::tools::TableDefault("link_scales"), wavefit::tools::TableHelp("link_scales"));
DEFINE_string(marker_map, wavefit::tools::TableDefault("marker_map"), wavefit::tools::TableHelp("marker_map"));
DEFINE_double(start, wavefit::tools::TableDouble("start"), wavefit::tools::TableHelp("start"));
DEFINE_double(end, wavefit::tools::TableDouble("end"), wavefit::tools::TableHelp("end"));
DEFINE_int32(seed, wavefit::tools::TableInt("seed"), wavefit::tools::TableHelp("seed"));
DEFINE_int32(degree, wavefit::tools::TableInt("degree"), wavefit::tools::TableHelp("degree"));
DEFINE_int32(level, wavefit::tools::TableInt("level"), wavefit::tools::TableHelp("level"));

namespace wavefit::tools {

std::string TableDefault(const char* name) { return core::OptionDefault(*core::FindFitOption(name)); }
double TableDouble(const char* name) { return std::stod(TableDefault(name)); }
int TableInt(const char* name) { return std::stoi(TableDefault(name)); }
bool TableBool(const char* name) { return TableDefault(name) == "true"; }
const char* TableHelp(const char* name) {
  // gflags keeps the pointer for the life of the program.
  static std::map<std::string, std::string> helps;
  return helps.emplace(name, core::OptionHelp(*core::FindFitOption(name))).first->second.c_str();
}

void RegisterOptionFlags(const char* file) {
  for (const core::OptionSpec& spec : core::FitOptionTable()) {
    gflags::CommandLineFlagInfo info;
    if (gflags::GetCommandLineFlagInfo(spec.name.c_str(), &info)) continue;
    // gflags keeps the name, help and storage pointers for the life of the program; the
    // registerer itself is only the act of registering.
    const char* name = strdup(spec.name.c_str());
    const char* help = strdup(core::OptionHelp(spec).c_str());
    const std::string value = core::OptionDefault(spec);
    switch (spec.type) {
      case core::OptionType::kBool:
        gflags::FlagRegisterer(name, help, file, new bool(value == "true"), new bool(value == "true"));
        break;
      case core::OptionType::kInt:
        gflags::FlagRegisterer(name, help, file, new gflags::int32(std::stoi(value)),
                               new gflags::int32(std::stoi(value)));
        break;
      case core::OptionType::kDouble:
        gflags::FlagRegisterer(name, help, file, new double(std::stod(value)), new double(std::stod(value)));
        break;
      case core::OptionType::kString:
        gflags::FlagRegisterer(name, help, file, new std::string(value), new std::string(value));
        break;
    }
  }
}

std::vector<std::string> OptionFlagNames() {
  std::vector<std::string> names;
  for (const core::OptionSpec& spec : core::FitOptionTable()) names.push_back(spec.name);
  return names;
}

bool FitRequestFromFlags(core::FitRequest* request, std::string* error) {
  for (const core::OptionSpec& spec : core::FitOptionTable()) {
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(spec.name.c_str(), &info) || info.is_default) continue;
    if (!core::SetFitOption(spec.name, info.current_value, "--", request, error)) return false;
  }
  return true;
}

bool LoadModelFromFlags(const std::string& command,
                        bool require_markerset,
                        kinematics::Model* model,
                        std::string* error,
                        std::vector<std::string>* links_only,
                        std::map<std::string, double>* stiffness) {
  if (FLAGS_model.empty()) {
    *error = "--model=FILE.urdf is required";
    return false;
  }
  if (require_markerset && FLAGS_markerset.empty()) {
    *error = "--markerset=FILE.csv is required";
    return false;
  }
  if (!std::isfinite(FLAGS_scale) || FLAGS_scale <= 0) {
    std::ostringstream message;
    message << "--scale: scale must be positive, got " << FLAGS_scale;
    *error = message.str();
    return false;
  }
  core::ModelFiles files;
  files.urdf = FLAGS_model;
  files.scale = FLAGS_scale;
  files.link_scales = FLAGS_link_scales;
  files.markerset = FLAGS_markerset;
  std::vector<std::string> warnings;
  const bool loaded = core::LoadModel(files, model, &warnings, error, links_only, stiffness);
  for (const std::string& warning : warnings) {
    std::fprintf(stderr, "wavefit %s: warning: %s\n", command.c_str(), warning.c_str());
  }
  return loaded;
}

bool LoadObservationsFromFlags(const std::string& command,
                               const std::string& path,
                               double start,
                               double end,
                               const kinematics::Model& model,
                               core::Observations* observations,
                               std::string* error) {
  core::ObservationLoadOptions options;
  options.start = start;
  options.end = end;
  // The fields are named as the flags --start and --end.
  if (!options.IsValid(error)) {
    *error = "--" + *error;
    return false;
  }
  if (!FLAGS_marker_map.empty() &&
      !io::ReadMarkerMap(FLAGS_marker_map, &options.file_to_model, error)) {
    return false;
  }
  core::ObservationLoadReport report;
  const bool loaded = core::LoadObservations(path, options, model, observations, &report, error);
  if (!report.unmatched_labels.empty()) {
    std::string list;
    for (const std::string& label : report.unmatched_labels) {
      list += (list.empty() ? "" : ", ") + label;
    }
    std::fprintf(stderr,
                 "wavefit %s: %zu file markers not in the marker set (ignored): %s\n",
                 command.c_str(),
                 report.unmatched_labels.size(),
                 list.c_str());
  }
  for (const std::string& missing : report.missing_markers) {
    std::fprintf(stderr,
                 "wavefit %s: warning: marker set marker %s is not in %s\n",
                 command.c_str(),
                 missing.c_str(),
                 path.c_str());
  }
  return loaded;
}

}  // namespace wavefit::tools
