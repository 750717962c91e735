#include "core/pipeline/internal/option_builders.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace wavefit::core::internal {
namespace {

bool ParseBool(const std::string& name, const std::string& text, bool* value, std::string* error) {
  if (text == "true" || text == "1") return *value = true, true;
  if (text == "false" || text == "0") return *value = false, true;
  *error = name + " must be true or false, got '" + text + "'";
  return false;
}

std::string Range(double min, double max) {
  std::ostringstream text;
  if (max == std::numeric_limits<double>::infinity()) {
    text << ">= " << min;
  } else {
    text << min << ".." << max;
  }
  return text.str();
}

}  // namespace


std::string DoubleText(double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return ec == std::errc() ? std::string(buffer, end) : std::string("nan");
}

bool ParseDouble(const std::string& name, const std::string& text, double* value, std::string* error) {
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(*value)) {
    *error = name + " must be a finite number, got '" + text + "'";
    return false;
  }
  return true;
}

bool ParseInt(const std::string& name, const std::string& text, int* value, std::string* error) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    *error = name + " must be an integer, got '" + text + "'";
    return false;
  }
  return true;
}

OptionSpec Double(const std::string& name, const std::string& unit, const std::string& doc, const std::string& field,
                  Field<double> ref, double min, double max, double unit_factor) {
  OptionSpec spec{name, OptionType::kDouble, unit, doc, field, nullptr, nullptr};
  spec.set = [=](const std::string& text, FitRequest* request, std::string* error) {
    double value = 0;
    if (!ParseDouble(name, text, &value, error)) return false;
    if (value < min || value > max) {
      *error = name + " must be " + Range(min, max) + (unit.empty() ? "" : " " + unit) + ", got " + text;
      return false;
    }
    ref(*request) = value * unit_factor;
    return true;
  };
  spec.get = [=](const FitRequest& request) {
    return DoubleText(ref(const_cast<FitRequest&>(request)) / unit_factor);
  };
  return spec;
}

OptionSpec Int(const std::string& name, const std::string& doc, const std::string& field, Field<int> ref, int min,
               int max) {
  OptionSpec spec{name, OptionType::kInt, "", doc, field, nullptr, nullptr};
  spec.set = [=](const std::string& text, FitRequest* request, std::string* error) {
    int value = 0;
    if (!ParseInt(name, text, &value, error)) return false;
    if (value < min || value > max) {
      *error = name + " must be " + (max == std::numeric_limits<int>::max() ? ">= " + std::to_string(min)
                                                                           : std::to_string(min) + ".." +
                                                                                 std::to_string(max)) +
               ", got " + text;
      return false;
    }
    ref(*request) = value;
    return true;
  };
  spec.get = [=](const FitRequest& request) { return std::to_string(ref(const_cast<FitRequest&>(request))); };
  return spec;
}

OptionSpec Bool(const std::string& name, const std::string& doc, const std::string& field, Field<bool> ref) {
  OptionSpec spec{name, OptionType::kBool, "", doc, field, nullptr, nullptr};
  spec.set = [=](const std::string& text, FitRequest* request, std::string* error) {
    return ParseBool(name, text, &ref(*request), error);
  };
  spec.get = [=](const FitRequest& request) {
    return std::string(ref(const_cast<FitRequest&>(request)) ? "true" : "false");
  };
  return spec;
}

OptionSpec String(const std::string& name, const std::string& doc, const std::string& field,
                  Field<std::string> ref) {
  OptionSpec spec{name, OptionType::kString, "", doc, field, nullptr, nullptr};
  spec.set = [=](const std::string& text, FitRequest* request, std::string*) {
    ref(*request) = text;
    return true;
  };
  spec.get = [=](const FitRequest& request) { return ref(const_cast<FitRequest&>(request)); };
  return spec;
}

OptionSpec Custom(const std::string& name, OptionType type, const std::string& doc, const std::string& field,
                  std::function<bool(const std::string&, FitRequest*, std::string*)> set,
                  std::function<std::string(const FitRequest&)> get) {
  return OptionSpec{name, type, "", doc, field, std::move(set), std::move(get)};
}

std::string Upper(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::toupper(c); });
  return text;
}
std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

}  // namespace wavefit::core::internal
