#pragma once

// The plug-in point for residuals beyond the marker observations and the smoothness prior
// (joint soft limits, a body point pulled along a path, foot contact, ...). A term is a class
// with its own options struct, constructed by the library user and pushed into the fit:
//
//   core::FitOptions options;
//   options.terms.push_back(std::make_shared<residuals::JointSoftLimitTerm>(
//       residuals::JointSoftLimitOptions{/*weight=*/100, /*margin=*/0.02}));
//
// The solver core calls AddTo() once per solve, after the marker residuals and the prior are in
// the problem, so a term works unchanged in every round of the adaptive loop (whose active basis
// changes between solves) and in every window of a long clip. The command line reaches terms
// through a name -> factory registry that lives in tools/ (tools/cli/term_registry.h).

#include <ceres/problem.h>

#include <map>
#include <string>
#include <vector>

#include "basis/multiresolution_basis.h"
#include "kinematics/model.h"
#include "residuals/coefficient_layout.h"
#include "residuals/frame_kinematics.h"
#include "residuals/observations.h"

namespace wavefit::residuals {

/// Parameter blocks that terms add of their own (a ground height, a per-term offset), by name.
/// The adaptive loop keeps one store for all its solves, so such a parameter carries over from
/// round to round; the fit reports the final values. Pointers stay valid for the store's life.
class TermParameters {
 public:
  /// The block `name`, created with `initial` on first use (its size is fixed from then on).
  /// @returns nullptr when `name` exists with another size.
  double* Block(const std::string& name, const std::vector<double>& initial);
  const std::map<std::string, std::vector<double>>& values() const { return values_; }

 private:
  std::map<std::string, std::vector<double>> values_;  // node-based: data() never moves
};

/// What a term sees of the problem being built. Times: s in [0, 1] is normalised time,
/// t = start_time + s * duration seconds.
struct TermContext {
  const kinematics::Model* model = nullptr;
  const Observations* observations = nullptr;
  /// The basis the coefficients are solved in (the equivalent lifted basis when the solve
  /// lifts complete levels, basis/lifting.h): the rows of `layout`.
  const basis::MultiresolutionBasis* basis = nullptr;
  CoefficientLayout* layout = nullptr;
  /// Forward kinematics of every frame at the current evaluation point (body poses, joint axes,
  /// marker positions and, when Ceres asks for Jacobians, marker Jacobians): valid inside a cost
  /// function's Evaluate, which Ceres calls after the cache's PrepareForEvaluation.
  const FrameKinematics* kinematics = nullptr;
  double start_time = 0;        ///< s
  double duration = 1;          ///< s
  double frame_rate = 0;        ///< Hz, of the marker data
  std::vector<double> frame_s;  ///< normalised time of every frame
  ceres::Problem* problem = nullptr;
  TermParameters* parameters = nullptr;

  /// A parameter block of the term's own (see TermParameters), added to the problem.
  double* AddParameterBlock(const std::string& name, const std::vector<double>& initial) const;
};

class ResidualTerm {
 public:
  virtual ~ResidualTerm() = default;
  /// A short name for reports ("joint_soft_limit").
  virtual std::string name() const = 0;
  /// Adds the term's residual blocks for the current active basis. @returns the number added.
  virtual int AddTo(const TermContext& context) const = 0;
};

}  // namespace wavefit::residuals
