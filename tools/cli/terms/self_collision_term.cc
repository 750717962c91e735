// The command line's self-collision penalty (residuals/self_collision.h): off by default, on in
// the robot profiles.

#include <sstream>

#include "residuals/self_collision.h"
#include "tools/cli/term_registry.h"

namespace wavefit::tools {
namespace {

std::shared_ptr<const residuals::ResidualTerm> CreateSelfCollisionTerm(
    const TermFlagValues& values, std::string* error) {
  const std::string& mode = values.at("self_collision");
  if (mode == "none") return nullptr;
  if (mode != "soft") {
    *error = "--self_collision must be none or soft, got '" + mode + "'";
    return nullptr;
  }
  residuals::SelfCollisionOptions options;
  if (!ParseTermNumber(values, "self_collision_weight", &options.weight, error) ||
      !ParseTermNumber(values, "self_collision_radius", &options.radius, error)) {
    return nullptr;
  }
  std::stringstream pairs(values.at("self_collision_exclude"));
  for (std::string pair; std::getline(pairs, pair, ',');) {
    if (pair.empty()) continue;
    const size_t colon = pair.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == pair.size() ||
        pair.find(':', colon + 1) != std::string::npos) {
      *error = "--self_collision_exclude: '" + pair + "' is not LINK:LINK";
      return nullptr;
    }
    options.excluded.push_back({pair.substr(0, colon), pair.substr(colon + 1)});
  }
  if (!options.IsValid(error)) {
    *error = "--self_collision: " + *error;
    return nullptr;
  }
  return std::make_shared<residuals::SelfCollisionTerm>(options);
}

}  // namespace

WAVEFIT_REGISTER_TERM(
    self_collision,
    TermRegistration{
        "self_collision",
        "Penalty on the penetration of link capsules (non-adjacent links).",
        {{"self_collision", "none", "none | soft: penalise links passing through each other."},
         {"self_collision_weight", "100", "Weight of the penetration penalty per pair and frame."},
         {"self_collision_radius",
          "0.04",
          "Radius of the capsules made from link segments (links without collision geometry), m."},
         {"self_collision_exclude",
          "",
          "Comma-separated LINK:LINK pairs never checked (parent-child pairs and pairs touching "
          "at the home pose are skipped anyway)."}},
        &CreateSelfCollisionTerm});

}  // namespace wavefit::tools
