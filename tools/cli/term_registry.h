#pragma once

// The command line's view of residual terms: each term the `wavefit fit` command offers
// registers a name, its flags and a factory that builds the typed term from the flag values.
// The library knows nothing of this (terms are plain classes there, residuals/residual_term.h).
// A registration is one file in tools/cli/terms/, compiled into the program itself, so it runs in
// static and shared builds alike:
//
//   WAVEFIT_REGISTER_TERM(joint_soft_limit, TermRegistration{
//       "joint_soft_limit",
//       "Soft penalty on joint positions beyond the model's limits.",
//       {{"joint_limits", "soft", "none | soft: ..."}, {"limit_weight", "100", "..."}},
//       &CreateJointSoftLimitTerm});
//
// The fit command turns every flag into a command-line flag (--joint_limits=soft), lists it in
// --help and passes the values to `create`.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "residuals/residual_term.h"

namespace wavefit::tools {

struct TermFlag {
  std::string name;  ///< Flag name, unique across terms and commands.
  std::string default_value;
  std::string help;
};

using TermFlagValues = std::map<std::string, std::string>;

struct TermRegistration {
  std::string name;
  std::string summary;
  std::vector<TermFlag> flags;
  /// Builds the term from flag values; nullptr with an empty error when the flags disable it,
  /// nullptr with `error` set (naming the flag) when a value is invalid.
  std::function<std::shared_ptr<const residuals::ResidualTerm>(const TermFlagValues& values,
                                                               std::string* error)>
      create;
};

bool RegisterTerm(const TermRegistration& registration);
const std::vector<TermRegistration>& RegisteredTerms();

/// The terms the flag values enable, in registration order; `values` holds every registered
/// flag (missing ones take their defaults). @returns false with the first term's error.
bool CreateTerms(const TermFlagValues& values,
                 std::vector<std::shared_ptr<const residuals::ResidualTerm>>* terms,
                 std::string* error);

/// Parses values[flag] as a finite number. @returns false with "--FLAG must be a number, got
/// 'X'".
bool ParseTermNumber(const TermFlagValues& values,
                     const std::string& flag,
                     double* value,
                     std::string* error);

}  // namespace wavefit::tools

#define WAVEFIT_REGISTER_TERM(id, ...) \
  static const bool wavefit_term_registered_##id = ::wavefit::tools::RegisterTerm(__VA_ARGS__)
