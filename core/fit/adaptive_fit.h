#pragma once

// The batch fit over a basis (paper §3): Method::kWavelet runs the adaptive loop of §3.3 over
// coarse B-splines and semiorthogonal wavelets; Method::kBSpline is its one-round case over a
// fixed B-spline level. Each round is one BasisProblem (core/fit/basis_problem.h) solved from the
// last round's coefficients; between rounds, wavelets whose coefficients are all small are
// removed (never re-added) and the next finer wavelets are considered where a frame's marker RMS
// is above the tolerance and above 1.1 times the per-frame IK's (the model's own error). Of
// those, the ones predicted to pay are added (RefinementOptions::min_gain), a level at least half
// active is completed; the loop stops when a round gains less than 1 % in marker RMS or less
// than min_gain in cost per doubling of the functions, nothing changes, or max_rounds
// (RoundSummary::stop says which).

#include <Eigen/Core>
#include <string>

#include "core/fit/fit_options.h"
#include "core/fit/fit_result.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// @param base_poses frames x 6 floating-base start (InitialBasePoses).
/// @returns false with a one-line error only for options or input that cannot be fitted.
bool FitAdaptive(const kinematics::Model& model,
                 const Observations& observations,
                 const FitOptions& options,
                 const Eigen::MatrixXd& base_poses,
                 FitResult* result,
                 std::string* error);

/// The basis a batch fit of a clip of `duration` seconds starts from: the coarse level of the
/// options (kWavelet, raised by one level per doubling of the clip beyond 5 s) or the fixed
/// B-spline level (kBSpline), with only the coarse B-splines active.
basis::MultiresolutionBasis StartBasis(const FitOptions& options, double duration);

}  // namespace wavefit::core
