// The command line's acceleration prior over the gaps the data leave
// (residuals/gap_acceleration_prior.h): off by default.

#include "residuals/gap_acceleration_prior.h"
#include "tools/cli/term_registry.h"

namespace wavefit::tools {
namespace {

std::shared_ptr<const residuals::ResidualTerm> CreateGapAccelerationPriorTerm(const TermFlagValues& values,
                                                                              std::string* error) {
  const std::string& mode = values.at("gap_prior");
  if (mode == "none") return nullptr;
  if (mode != "acceleration") {
    *error = "--gap_prior must be none or acceleration, got '" + mode + "'";
    return nullptr;
  }
  residuals::GapAccelerationPriorOptions options;
  if (!ParseTermNumber(values, "gap_prior_weight", &options.weight, error) ||
      !ParseTermNumber(values, "gap_prior_min_s", &options.min_gap_s, error)) {
    return nullptr;
  }
  if (!options.IsValid(error)) {
    *error = std::string(error->rfind("weight", 0) == 0 ? "--gap_prior_weight: " : "--gap_prior_min_s: ") + *error;
    return nullptr;
  }
  return std::make_shared<residuals::GapAccelerationPriorTerm>(options);
}

}  // namespace

WAVEFIT_REGISTER_TERM(
    gap_acceleration_prior,
    TermRegistration{
        "gap_acceleration_prior",
        "Acceleration prior on each DOF over the gaps where no visible marker depends on it.",
        {{"gap_prior",
          "none",
          "none | acceleration: penalise joint accelerations where no visible marker depends on "
          "the joint, so the smoothest bridge in acceleration spans a long dropout."},
         {"gap_prior_weight", "1e-5", "Weight of the gap acceleration prior per frame, (rad/s^2)^-2."},
         {"gap_prior_min_s", "0.5", "Gaps shorter than this are left to the smoothness prior, s."}},
        &CreateGapAccelerationPriorTerm});

}  // namespace wavefit::tools
