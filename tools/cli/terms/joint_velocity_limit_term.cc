// The command line's joint velocity (and acceleration) limits (residuals/joint_velocity_limit.h):
// off by default, on in the robot profiles, where the trajectory goes to motors.

#include "residuals/joint_velocity_limit.h"
#include "tools/cli/term_registry.h"

namespace wavefit::tools {
namespace {

std::shared_ptr<const residuals::ResidualTerm> CreateJointVelocityLimitTerm(
    const TermFlagValues& values, std::string* error) {
  const std::string& mode = values.at("velocity_limits");
  if (mode == "none") return nullptr;
  if (mode != "soft") {
    *error = "--velocity_limits must be none or soft, got '" + values.at("velocity_limits") + "'";
    return nullptr;
  }
  residuals::JointVelocityLimitOptions options;
  double margin_percent = 0;
  if (!ParseTermNumber(values, "velocity_limit_weight", &options.weight, error) ||
      !ParseTermNumber(values, "velocity_limit_margin_percent", &margin_percent, error) ||
      !ParseTermNumber(values, "acceleration_limit", &options.acceleration, error) ||
      !ParseTermNumber(values, "velocity_limit_rate", &options.sample_rate_hz, error)) {
    return nullptr;
  }
  options.margin = margin_percent / 100;
  if (!options.IsValid(error)) {
    const std::string& field = *error;
    const char* flag = field.rfind("weight", 0) == 0         ? "--velocity_limit_weight"
                       : field.rfind("margin", 0) == 0       ? "--velocity_limit_margin_percent"
                       : field.rfind("acceleration", 0) == 0 ? "--acceleration_limit"
                                                             : "--velocity_limit_rate";
    *error = std::string(flag) + ": " + field;
    return nullptr;
  }
  return std::make_shared<residuals::JointVelocityLimitTerm>(options);
}

}  // namespace

WAVEFIT_REGISTER_TERM(
    joint_velocity_limit,
    TermRegistration{
        "joint_velocity_limit",
        "Soft penalty on joint velocities beyond the URDF's velocity limits (and accelerations "
        "beyond a bound).",
        {{"velocity_limits",
          "none",
          "none | soft: penalise joint velocities beyond the URDF's <limit velocity>."},
         {"velocity_limit_weight",
          "1",
          "Weight of the velocity (and acceleration) penalty per sample."},
         {"velocity_limit_margin_percent",
          "5",
          "The penalty starts this far below each velocity limit, percent."},
         {"acceleration_limit",
          "0",
          "Also penalise |joint acceleration| above this, rad/s^2; 0: none."},
         {"velocity_limit_rate",
          "0",
          "Also check the limits at this rate, Hz (set it to --rate); 0: frames and knots."}},
        &CreateJointVelocityLimitTerm});

}  // namespace wavefit::tools
