#include "residuals/residual_term.h"

namespace wavefit::residuals {

namespace {
std::vector<TermRegistration>& Registry() {
  static std::vector<TermRegistration> registry;
  return registry;
}
}  // namespace

bool RegisterResidualTerm(const TermRegistration& registration) {
  Registry().push_back(registration);
  return true;
}

const std::vector<TermRegistration>& RegisteredResidualTerms() { return Registry(); }

}  // namespace wavefit::residuals
