#pragma once

// The bookkeeping of the adaptive loop (paper §3.3), kept apart from the loop itself
// (core/fit/adaptive_fit.cc): which wavelets to add where the fit is poor, which intervals have
// stalled, and carrying coefficients over from one active set to the next.

#include <Eigen/Core>
#include <set>
#include <tuple>
#include <vector>

#include "basis/multiresolution_basis.h"

namespace wavefit::core::internal {

/// Active functions per level: [0] the coarse B-splines, [1 + j - L] wavelets of level j,
/// trailing empty levels dropped.
std::vector<int> FunctionsPerLevel(const basis::MultiresolutionBasis& basis);

using FunctionKey = std::tuple<bool, int, int>;  // (is_wavelet, level, index)
FunctionKey KeyOf(const basis::FunctionId& id);

/// Rows of `old_coefficients` (over `old_active`) carried over to the basis's active set; new
/// functions start at zero.
Eigen::MatrixXd Remap(const std::vector<basis::FunctionId>& old_active,
                      const Eigen::MatrixXd& old_coefficients,
                      const basis::MultiresolutionBasis& basis);

/// Refinement step: for every maximal run of `poor` frames, activates the wavelets of the
/// coarsest level that has inactive, never-removed (`banned`) ones centred in (or next to) the
/// run. `refined` receives the frames of the runs refined. @returns the number added.
int AddWaveletsWherePoor(const std::vector<bool>& poor,
                         const std::set<FunctionKey>& banned,
                         const std::vector<double>& frame_s,
                         basis::MultiresolutionBasis* basis,
                         std::vector<bool>* refined);

/// Activates the rest of every wavelet level at least half active and with no banned wavelet:
/// a complete level costs the solve nothing per frame (it is solved as the B-splines of the next
/// level, basis/lifting.h), while a partly active one adds about 2m + 1 functions to each frame
/// it covers. @returns the number added.
int CompleteLevels(const std::set<FunctionKey>& banned, basis::MultiresolutionBasis* basis);

/// Marks `stalled` the frames refined last round whose error fell by less than
/// `min_improvement` (paper §4: the remaining error is model error). With the per-frame IK's
/// errors at hand (`floor`, empty otherwise), a frame fitted more than twice as badly as the
/// IK fits it is not stalled.
void MarkStalled(const std::vector<double>& per_frame_rms,
                 const std::vector<double>& previous_rms,
                 const std::vector<bool>& refined,
                 const std::vector<double>& floor,
                 double min_improvement,
                 std::vector<bool>* stalled);

/// Extra levels for a clip of `duration` seconds: ceil(log2(duration / 5 s)), 0 up to 5 s.
int LevelShift(double duration);

/// The coarsest level (0..12) whose knots are at most 5/64 s apart over `duration` seconds.
int LevelForKnotSpacing(double duration);

}  // namespace wavefit::core::internal
