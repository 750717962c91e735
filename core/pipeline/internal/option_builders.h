#pragma once

// The builders of the option table's entries (core/pipeline/option_table.h): each makes the `set`
// and `get` of one kind of field, so an entry is its name, doc and field.

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/pipeline/option_table.h"

namespace wavefit::core::internal {

/// Shortest text that reads back as the same double.
std::string DoubleText(double value);
bool ParseDouble(const std::string& name, const std::string& text, double* value, std::string* error);
bool ParseInt(const std::string& name, const std::string& text, int* value, std::string* error);
std::string Upper(std::string text);
std::string Lower(std::string text);

template <typename T>
using Field = T& (*)(FitRequest&);

/// A number in the option's unit: the field holds `unit_factor` times the text's value (the
/// field in metres, the option in millimetres).
OptionSpec Double(const std::string& name, const std::string& unit, const std::string& doc, const std::string& field,
                  Field<double> ref, double min = -std::numeric_limits<double>::infinity(),
                  double max = std::numeric_limits<double>::infinity(), double unit_factor = 1);
OptionSpec Int(const std::string& name, const std::string& doc, const std::string& field, Field<int> ref,
               int min = std::numeric_limits<int>::min(), int max = std::numeric_limits<int>::max());
OptionSpec Bool(const std::string& name, const std::string& doc, const std::string& field, Field<bool> ref);
OptionSpec String(const std::string& name, const std::string& doc, const std::string& field, Field<std::string> ref);
/// An option that sets something other than one field.
OptionSpec Custom(const std::string& name, OptionType type, const std::string& doc, const std::string& field,
                  std::function<bool(const std::string&, FitRequest*, std::string*)> set,
                  std::function<std::string(const FitRequest&)> get);

/// One of a few names; `choices` is the error's list ("wavelet, bspline or sequential").
template <typename E>
OptionSpec Choice(const std::string& name, const std::string& doc, const std::string& field, Field<E> ref,
                  bool (*parse)(const std::string&, E*), std::string (*format)(E), const std::string& choices) {
  OptionSpec spec{name, OptionType::kString, "", doc, field, nullptr, nullptr};
  spec.set = [=](const std::string& text, FitRequest* request, std::string* error) {
    if (parse(text, &ref(*request))) return true;
    *error = name + " must be " + choices + ", got '" + text + "'";
    return false;
  };
  spec.get = [=](const FitRequest& request) { return format(ref(const_cast<FitRequest&>(request))); };
  return spec;
}

/// A Ceres setting that the batch solve and the per-frame IK share.
template <typename Apply>
void BothSolvers(FitRequest* request, Apply apply) {
  apply(&request->fit.solver.ceres);
  apply(&request->fit.frame_ik.solver);
}

/// The entries by group, in --help's order (option_groups.cc, output_option_groups.cc,
/// robot_option_groups.cc).
std::vector<OptionSpec> InputOptions();
std::vector<OptionSpec> BasisAndPriorOptions();
std::vector<OptionSpec> LoopAndLossOptions();
std::vector<OptionSpec> SolverOptionsTable();
std::vector<OptionSpec> CalibrationOptionsTable();
std::vector<OptionSpec> AnalysisAndOutputOptions();
std::vector<OptionSpec> RobotStageOptionsTable();

}  // namespace wavefit::core::internal
