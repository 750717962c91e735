// The command line's joint soft limits (residuals/joint_soft_limit.h): on by default, since a
// trajectory outside the robot's limits cannot be executed.

#include <cmath>

#include "residuals/joint_soft_limit.h"
#include "tools/cli/term_registry.h"

namespace wavefit::tools {
namespace {

std::shared_ptr<const residuals::ResidualTerm> CreateJointSoftLimitTerm(
    const TermFlagValues& values, std::string* error) {
  const std::string& mode = values.at("joint_limits");
  if (mode == "none") return nullptr;
  if (mode != "soft") {
    *error = "--joint_limits must be none or soft, got '" + mode + "'";
    return nullptr;
  }
  residuals::JointSoftLimitOptions options;
  double margin_deg = 0;
  if (!ParseTermNumber(values, "limit_weight", &options.weight, error)) return nullptr;
  if (!ParseTermNumber(values, "limit_margin_deg", &margin_deg, error)) return nullptr;
  if (!(options.weight > 0)) {
    *error = "--limit_weight must be a positive number, got '" + values.at("limit_weight") + "'";
    return nullptr;
  }
  if (!(margin_deg >= 0) || margin_deg > 90) {
    *error =
        "--limit_margin_deg must be between 0 and 90, got '" + values.at("limit_margin_deg") + "'";
    return nullptr;
  }
  options.margin = margin_deg * M_PI / 180;
  return std::make_shared<residuals::JointSoftLimitTerm>(options);
}

}  // namespace

WAVEFIT_REGISTER_TERM(
    joint_soft_limit,
    TermRegistration{
        "joint_soft_limit",
        "Soft penalty on joint positions beyond the model's limits.",
        {{"joint_limits",
          "soft",
          "none | soft: penalise joint positions beyond the model's limits (less the margin)."},
         {"limit_weight",
          "100",
          "Weight of the soft joint-limit penalty per sample (relative to marker residuals in "
          "metres)."},
         {"limit_margin_deg",
          "1",
          "The penalty starts this far inside each joint limit, degrees."}},
        &CreateJointSoftLimitTerm});

}  // namespace wavefit::tools
