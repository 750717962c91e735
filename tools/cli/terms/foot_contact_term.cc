// The command line's foot contact (residuals/foot_contact.h): off by default (the plain
// performer fit follows the markers alone), on in the robot profiles. --foot_contact=auto takes
// the stances from the capture, --foot_contact=FILE.csv from a schedule file (read here, so a
// bad file stops the fit before anything is written).

#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "residuals/foot_contact.h"
#include "tools/cli/term_registry.h"

namespace wavefit::tools {
namespace {

std::shared_ptr<const residuals::ResidualTerm> CreateFootContactTerm(const TermFlagValues& values,
                                                                     std::string* error) {
  const std::string& mode = values.at("foot_contact");
  if (mode == "none") return nullptr;
  residuals::FootContactOptions options;
  if (mode != "auto") {
    if (mode.empty() || mode.size() < 4 || mode.compare(mode.size() - 4, 4, ".csv") != 0) {
      *error = "--foot_contact must be none, auto or a schedule .csv file, got '" + mode + "'";
      return nullptr;
    }
    if (!residuals::ReadContactSchedule(mode, &options.schedule, error)) return nullptr;
    options.use_schedule = true;
  }
  std::stringstream links(values.at("foot_links"));
  for (std::string link; std::getline(links, link, ',');)
    if (!link.empty()) options.foot_links.push_back(link);
  if (values.at("ground_height") != "auto" &&
      !ParseTermNumber(values, "ground_height", &options.ground_height, error)) {
    *error += " or auto";
    return nullptr;
  }
  const std::string& velocity = values.at("ground_velocity");
  if (velocity != "auto") {
    std::stringstream parts(velocity);
    std::string part;
    int i = 0;
    bool ok = true;
    for (; std::getline(parts, part, ',') && ok; ++i) {
      char* end = nullptr;
      const double v = std::strtod(part.c_str(), &end);
      ok = i < 3 && !part.empty() && end == part.c_str() + part.size() && std::isfinite(v);
      if (ok) options.ground_velocity[i] = v;
    }
    if (!ok || i != 3) {
      *error = "--ground_velocity must be auto or VX,VY,VZ in m/s, got '" + velocity + "'";
      return nullptr;
    }
    options.estimate_ground_velocity = false;
  }
  double min_ms = 0;
  if (!ParseTermNumber(values, "foot_slide_weight", &options.slide_weight, error) ||
      !ParseTermNumber(values, "foot_ground_weight", &options.ground_weight, error) ||
      !ParseTermNumber(values, "foot_floor_weight", &options.floor_weight, error) ||
      !ParseTermNumber(values, "foot_contact_height", &options.contact_height, error) ||
      !ParseTermNumber(values, "stance_min_ms", &min_ms, error)) {
    return nullptr;
  }
  options.detection.min_duration = min_ms / 1000;
  if (!options.IsValid(error)) {
    *error = "--foot_contact: " + *error;
    return nullptr;
  }
  return std::make_shared<residuals::FootContactTerm>(options);
}

}  // namespace

WAVEFIT_REGISTER_TERM(
    foot_contact,
    TermRegistration{
        "foot_contact",
        "Feet that do not slide during stance, rest on the ground and never go below it.",
        {{"foot_contact",
          "none",
          "none | auto (stances from the foot markers' heights and speeds) | SCHEDULE.csv (rows "
          "foot,start_s,end_s: foot link, seconds)."},
         {"foot_links",
          "",
          "Comma-separated foot links; empty: links with collision spheres, else with a heel "
          "marker."},
         {"ground_height", "auto", "Ground height, m; auto: estimated from the stances."},
         {"ground_velocity",
          "auto",
          "Velocity of the ground (a treadmill's belt), VX,VY,VZ in m/s; auto: estimated from the "
          "feet (zero overground)."},
         {"foot_slide_weight", "10", "Weight of the no-slide residual per contact point and frame."},
         {"foot_ground_weight", "10", "Weight of the rest-on-ground residual during stance."},
         {"foot_floor_weight", "100", "Weight of the below-ground penalty at every frame."},
         {"foot_contact_height",
          "0.03",
          "A contact point is held during a stance only at frames where, at the solve's start, "
          "it is within this height of the foot's lowest contact point, m."},
         {"stance_min_ms", "50", "Shortest stance kept by the detection, ms."}},
        &CreateFootContactTerm});

}  // namespace wavefit::tools
