#pragma once

// Every option of a fit request, declared once: its name (the `wavefit fit` flag and the Python
// keyword; Python spells `lambda` as `lambda_`), the field it sets, its type, unit and one-line
// doc. The command line's flags and --help, the Python keywords and report.json's "options" are
// all made from this table. Defaults are FitRequest's own (core/pipeline/fit_request.h): the
// table reads them back with `get`, so they are written nowhere else.

#include <functional>
#include <string>
#include <vector>

#include "core/pipeline/fit_request.h"

namespace wavefit::core {

/// The type of an option's text, as gflags stores it.
enum class OptionType { kBool, kInt, kDouble, kString };

struct OptionSpec {
  std::string name;
  OptionType type = OptionType::kString;
  std::string unit;  ///< Of the option's text: "m", "mm", "s", "Hz", "deg", ""...
  std::string doc;   ///< One line.
  /// The names the library's own errors give the fields it sets ("basis.coarse_level"; several
  /// separated by spaces), empty if none.
  std::string field;
  /// Sets the request from the option's text. @returns false with an error that names the
  /// option without dashes ("lambda must be a number or auto, got 'x'").
  std::function<bool(const std::string& text, FitRequest* request, std::string* error)> set;
  /// The option's value in `request` as text that `set` reads back.
  std::function<std::string(const FitRequest& request)> get;
};

/// The table, in the order --help lists it.
const std::vector<OptionSpec>& FitOptionTable();

/// The entry named `name`, or null.
const OptionSpec* FindFitOption(const std::string& name);

/// The default of `spec` (its value in a default FitRequest), as text.
std::string OptionDefault(const OptionSpec& spec);

/// The doc with the unit and default appended, as --help shows it.
std::string OptionHelp(const OptionSpec& spec);

/// Sets option `name` from `text`. @returns false with a one-line error naming the option
/// (prefixed by `prefix`, "--" for the command line) for an unknown name or a bad value.
bool SetFitOption(const std::string& name, const std::string& text, const std::string& prefix, FitRequest* request,
                  std::string* error);

/// `message` with the library's field names ("prior.lambda", "window_seconds") replaced by the
/// options that set them, each prefixed by `prefix`.
std::string InOptionNames(const std::string& message, const std::string& prefix);

/// Every option's value, by name, for report.json's "options" (numbers and booleans typed).
/// The input and output paths are left out: they say where, not how.
std::vector<std::pair<std::string, std::string>> OptionValues(const FitRequest& request);

}  // namespace wavefit::core
