#pragma once

// FitTrajectory: q(t) from a capture's observations by the method the options name (paper
// eq. 5 by the batch methods, core/fit/adaptive_fit.h; eq. 2 frame by frame, core/fit/frame_ik.h).
// Long clips go through FitTrajectoryWindowed (core/fit/windowed_fit.h), which calls this per window.

#include <string>

#include "core/fit/fit_options.h"
#include "core/fit/fit_result.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// Recovers q(t) from the observations (paper eq. 5). Never aborts on non-convergence: the
/// summary says how each solve ended. @returns false with a one-line error only for input that
/// cannot be fitted (no frame with a body of 3 visible markers, invalid options).
bool FitTrajectory(const kinematics::Model& model,
                   const Observations& observations,
                   const FitOptions& options,
                   FitResult* result,
                   std::string* error);

}  // namespace wavefit::core
