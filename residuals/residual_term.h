#pragma once

// The plug-in point for residual types beyond the marker observations and the smoothness prior
// (joint soft limits, ...). A new residual is one file in residuals/ that defines its cost
// function and a ResidualTerm, plus one registration line:
//
//   WAVEFIT_REGISTER_RESIDUAL_TERM(joint_soft_limit, {
//       "joint_limits",                                   // name
//       "Soft penalty on joint positions beyond the model's limits.",
//       {{"joint_limits", "none", "none|soft"}, {"limit_weight", "10", "..."}},   // options
//       &CreateJointSoftLimitTerm});
//
// The `wavefit fit` command turns every option into a command-line flag (--joint_limits=soft),
// lists it in --help and passes the values to `create`, which returns nullptr when the term is
// disabled. The solver core calls AddTo() for every enabled term after each change of the active
// basis, so terms work unchanged in every round of the adaptive loop and in every window.

#include <ceres/problem.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "basis/multiresolution_basis.h"
#include "kinematics/model.h"
#include "residuals/coefficient_layout.h"

namespace wavefit::residuals {

/// What a term sees of the problem being built. Times: s in [0, 1] is normalised time,
/// t = start_time + s * duration seconds.
struct TermContext {
  const kinematics::Model* model = nullptr;
  const basis::MultiresolutionBasis* basis = nullptr;
  CoefficientLayout* layout = nullptr;
  double start_time = 0;      ///< s
  double duration = 1;        ///< s
  double frame_rate = 0;      ///< Hz, of the marker data
  std::vector<double> frame_s;  ///< normalised time of every frame
  ceres::Problem* problem = nullptr;
};

class ResidualTerm {
 public:
  virtual ~ResidualTerm() = default;
  /// Adds the term's residual blocks for the current active basis. @returns the number added.
  virtual int AddTo(const TermContext& context) const = 0;
};

struct TermOption {
  std::string name;           ///< Flag name, unique across terms.
  std::string default_value;
  std::string help;
};

using OptionValues = std::map<std::string, std::string>;

struct TermRegistration {
  std::string name;
  std::string summary;
  std::vector<TermOption> options;
  /// Builds the term from option values; nullptr with an empty error when disabled, nullptr
  /// with `error` set when a value is invalid.
  std::function<std::unique_ptr<ResidualTerm>(const OptionValues& values, std::string* error)> create;
};

bool RegisterResidualTerm(const TermRegistration& registration);
const std::vector<TermRegistration>& RegisteredResidualTerms();

}  // namespace wavefit::residuals

#define WAVEFIT_REGISTER_RESIDUAL_TERM(id, ...) \
  static const bool wavefit_residual_term_##id = ::wavefit::residuals::RegisterResidualTerm(__VA_ARGS__)
