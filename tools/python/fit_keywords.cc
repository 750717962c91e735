#include "tools/python/fit_keywords.h"

#include <cstdio>
#include <map>

#include "core/pipeline/option_table.h"
#include "tools/cli/term_registry.h"

namespace wavefit::python {
namespace {

// The command line's input files: in Python the objects fit() is given carry them.
const char* InputObject(const std::string& name) {
  static const std::map<std::string, const char*> kInputs = {
      {"markers", "pass the capture to wavefit.read_markers (or wavefit.Markers)"},
      {"start", "pass it to wavefit.read_markers"},
      {"end", "pass it to wavefit.read_markers"},
      {"marker_map", "give wavefit.Markers the model's labels (or rename markers.labels)"},
      {"model", "pass it to wavefit.Model.from_urdf"},
      {"markerset", "pass it to wavefit.Model.from_urdf"},
      {"scale", "pass it to wavefit.Model.from_urdf"},
      {"link_scales", "pass it to wavefit.Model.from_urdf"},
  };
  const auto found = kInputs.find(name);
  return found == kInputs.end() ? nullptr : found->second;
}

std::string Keyword(const std::string& name) { return name == "lambda" ? "lambda_" : name; }

bool IsBool(const py::handle& value) {
  return py::isinstance<py::bool_>(value) ||
         py::type::of(value).attr("__name__").cast<std::string>() == "bool_";
}

bool IsNumber(const py::handle& value) {
  return !IsBool(value) && (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value) ||
                            py::hasattr(value, "__float__"));
}

// The shortest decimal is not needed, only an exact one: 17 significant digits read back as the
// same double, as Python's format(x, '.17g').
std::string DoubleText(const py::handle& value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", value.cast<double>());
  return text;
}

std::string StringText(const std::string& keyword, const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  // Paths (out, clean_markers, dump_jacobian) may be os.PathLike.
  if (py::hasattr(value, "__fspath__"))
    return py::module_::import("os").attr("fspath")(value).cast<std::string>();
  ThrowValue(keyword + " must be a string, got " + Repr(value));
}

// `value` as the option's text, checked against the option's type.
std::string OptionText(const core::OptionSpec& spec, const py::handle& value) {
  const std::string keyword = Keyword(spec.name);
  if (spec.name == "lambda") {
    if (py::isinstance<py::str>(value) && value.cast<std::string>() == "auto") return "auto";
    if (!IsNumber(value)) ThrowValue(keyword + " must be a number or \"auto\", got " + Repr(value));
    return DoubleText(value);
  }
  switch (spec.type) {
    case core::OptionType::kBool:
      if (!IsBool(value)) ThrowValue(keyword + " must be True or False, got " + Repr(value));
      return py::bool_(py::reinterpret_borrow<py::object>(value)).cast<bool>() ? "true" : "false";
    case core::OptionType::kInt:
      if (IsBool(value) || !(py::isinstance<py::int_>(value) || py::hasattr(value, "__index__"))) {
        ThrowValue(keyword + " must be an integer, got " + Repr(value));
      }
      return py::str(py::int_(py::reinterpret_borrow<py::object>(value))).cast<std::string>();
    case core::OptionType::kDouble:
      if (!IsNumber(value)) ThrowValue(keyword + " must be a number, got " + Repr(value));
      return DoubleText(value);
    case core::OptionType::kString:
      break;
  }
  return StringText(keyword, value);
}

// A term's options are text to its factory, as on the command line.
std::string TermText(const std::string& keyword, const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (IsBool(value))
    return py::bool_(py::reinterpret_borrow<py::object>(value)).cast<bool>() ? "true" : "false";
  if (IsNumber(value)) return DoubleText(value);
  ThrowValue(keyword + " must be a string or a number, got " + Repr(value));
}

bool IsTermOption(const std::string& name) {
  for (const auto& term : tools::RegisteredTerms()) {
    for (const auto& flag : term.flags) {
      if (flag.name == name) return true;
    }
  }
  return false;
}

// A registered term's error names its command-line flag ("--limit_weight must be ..."); the
// keyword is the same name without the dashes.
std::string WithoutDashes(std::string message) {
  for (size_t at; (at = message.find("--")) != std::string::npos;) message.erase(at, 2);
  return message;
}

}  // namespace

core::FitRequest FitRequestFromKeywords(const PyMarkers& markers,
                                        const PyModel& model,
                                        const py::object& method,
                                        const py::dict& keywords) {
  core::FitRequest request;
  // Where the inputs came from, for the report (the fit itself takes the objects).
  if (markers.data->source != kArraysSource) request.markers = markers.data->source;
  request.start = markers.start;
  request.end = markers.end;
  request.model_files.urdf = model.urdf;
  request.model_files.markerset = model.markerset;
  request.model_files.link_scales = model.link_scales;
  request.model_files.scale = model.scale;
  request.calibration.marker_stiffness = model.marker_stiffness;
  std::string error;
  if (!py::isinstance<py::str>(method)) ThrowValue("method must be a string, got " + Repr(method));
  if (!core::SetFitOption("method", method.cast<std::string>(), "", &request, &error))
    ThrowValue(error);
  tools::TermFlagValues term_values;
  for (const auto& [key, value] : keywords) {
    const std::string keyword = py::str(key).cast<std::string>();
    const std::string name = keyword == "lambda_" ? "lambda" : keyword;
    if (IsTermOption(name)) {
      term_values[name] = TermText(keyword, value);
      continue;
    }
    const core::OptionSpec* spec = core::FindFitOption(name);
    if (spec == nullptr || name == "method") {
      ThrowValue("unknown option '" + keyword + "' (see wavefit.option_names())");
    }
    if (const char* where = InputObject(name))
      ThrowValue(name + " is not a keyword of fit(): " + where);
    if (!core::SetFitOption(name, OptionText(*spec, value), "", &request, &error))
      ThrowValue(error);
  }
  if (!tools::CreateTerms(term_values, &request.fit.terms, &error))
    ThrowValue(WithoutDashes(error));
  if (!request.IsValid(&error)) ThrowValue(error);
  return request;
}

std::vector<std::string> KeywordNames() {
  std::vector<std::string> names;
  for (const core::OptionSpec& spec : core::FitOptionTable()) {
    if (InputObject(spec.name) == nullptr && spec.name != "method")
      names.push_back(Keyword(spec.name));
  }
  for (const auto& term : tools::RegisteredTerms()) {
    for (const auto& flag : term.flags) names.push_back(flag.name);
  }
  return names;
}

}  // namespace wavefit::python
