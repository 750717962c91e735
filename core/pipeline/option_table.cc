#include "core/pipeline/option_table.h"

#include <sstream>

#include "core/pipeline/field_names.h"
#include "core/pipeline/internal/option_builders.h"

namespace wavefit::core {

const std::vector<OptionSpec>& FitOptionTable() {
  static const std::vector<OptionSpec> table = [] {
    std::vector<OptionSpec> all;
    for (auto group : {internal::InputOptions, internal::BasisAndPriorOptions, internal::LoopAndLossOptions,
                       internal::SolverOptionsTable, internal::CalibrationOptionsTable,
                       internal::AnalysisAndOutputOptions,
                       internal::RobotStageOptionsTable}) {
      for (OptionSpec& spec : group()) all.push_back(std::move(spec));
    }
    return all;
  }();
  return table;
}

const OptionSpec* FindFitOption(const std::string& name) {
  for (const OptionSpec& spec : FitOptionTable()) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

std::string OptionDefault(const OptionSpec& spec) {
  static const FitRequest defaults;
  return spec.get(defaults);
}

std::string OptionHelp(const OptionSpec& spec) {
  std::string help = spec.doc;
  if (!spec.unit.empty()) help += " Unit: " + spec.unit + ".";
  return help;
}

bool SetFitOption(const std::string& name, const std::string& text, const std::string& prefix, FitRequest* request,
                  std::string* error) {
  const OptionSpec* spec = FindFitOption(name);
  if (spec == nullptr) {
    *error = "unknown option '" + prefix + name + "'";
    return false;
  }
  if (spec->set(text, request, error)) return true;
  *error = prefix + *error;
  return false;
}

std::string InOptionNames(const std::string& message, const std::string& prefix) {
  return RenameFields(message, [&](const std::string& word) {
    for (const OptionSpec& spec : FitOptionTable()) {
      std::istringstream fields(spec.field);
      for (std::string field; fields >> field;) {
        if (word == field) return prefix + spec.name;
      }
    }
    return word;
  });
}

std::vector<std::pair<std::string, std::string>> OptionValues(const FitRequest& request) {
  static const char* const kWhere[] = {"markers", "model", "markerset", "link_scales", "marker_map", "out",
                                       "calibration_markers", "clean_markers", "dump_jacobian"};
  std::vector<std::pair<std::string, std::string>> values;
  for (const OptionSpec& spec : FitOptionTable()) {
    bool where = false;
    for (const char* name : kWhere) where = where || spec.name == name;
    if (!where) values.emplace_back(spec.name, spec.get(request));
  }
  return values;
}

bool FitRequest::IsValid(std::string* error, const std::string& prefix) const {
  if (!fit.IsValid(error) || !window.IsValid(error)) {
    *error = InOptionNames(*error, prefix);
    return false;
  }
  if (!calibration_markers.empty() && !calibrate) {
    *error = prefix + "calibration_markers needs " + prefix + "calibrate";
    return false;
  }
  if (calibrate && !calibration.estimate_scales && !calibration.estimate_offsets) {
    *error = prefix + "calibrate_scales and " + prefix + "calibrate_offsets are both false: nothing to calibrate";
    return false;
  }
  if (calibrate && !calibration.IsValid(error)) return false;
  if (!robot.IsValid(error)) return *error = prefix + *error, false;
  return true;
}

}  // namespace wavefit::core
