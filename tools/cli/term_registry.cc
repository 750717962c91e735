#include "tools/cli/term_registry.h"

#include <cmath>
#include <cstdlib>

namespace wavefit::tools {

namespace {
std::vector<TermRegistration>& Registry() {
  static std::vector<TermRegistration> registry;
  return registry;
}
}  // namespace

bool RegisterTerm(const TermRegistration& registration) {
  Registry().push_back(registration);
  return true;
}

const std::vector<TermRegistration>& RegisteredTerms() { return Registry(); }

bool CreateTerms(const TermFlagValues& values,
                 std::vector<std::shared_ptr<const residuals::ResidualTerm>>* terms,
                 std::string* error) {
  for (const TermRegistration& term : RegisteredTerms()) {
    TermFlagValues own;
    for (const TermFlag& flag : term.flags) {
      const auto it = values.find(flag.name);
      own[flag.name] = it != values.end() ? it->second : flag.default_value;
    }
    error->clear();
    auto created = term.create(own, error);
    if (!error->empty()) return false;
    if (created) terms->push_back(std::move(created));
  }
  return true;
}

bool ParseTermNumber(const TermFlagValues& values,
                     const std::string& flag,
                     double* value,
                     std::string* error) {
  const std::string& text = values.at(flag);
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(*value)) {
    *error = "--" + flag + " must be a number, got '" + text + "'";
    return false;
  }
  return true;
}

}  // namespace wavefit::tools
