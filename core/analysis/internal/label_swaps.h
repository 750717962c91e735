#pragma once

// Label swaps (core/analysis/data_quality.h, LabelSwap): two labels exchanged over a run of
// frames, found from the fit's residuals and the capture's own rigid-body distances, in passes
// that undo what the earlier ones found (swaps sharing a marker compose).

#include <vector>

#include "core/analysis/data_quality.h"
#include "core/analysis/internal/sample_grid.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core::internal {

/// The swaps of the labelling `grid` holds, by pass and time. `threshold` is the residual (m)
/// a sample must be off its label to count against it. `undone` receives the labelling with
/// the swaps undone.
std::vector<LabelSwap> FindSwaps(const kinematics::Model& model,
                                 const Observations& observations,
                                 const SampleGrid& grid,
                                 double threshold,
                                 const DataQualityOptions& options,
                                 SampleGrid* undone);

}  // namespace wavefit::core::internal
