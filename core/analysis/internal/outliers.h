#pragma once

// Outlier samples (core/analysis/data_quality.h, OutlierSample): far from the fit and from their
// neighbours' residuals, and off their own path.

#include <vector>

#include "core/analysis/data_quality.h"
#include "core/analysis/internal/sample_grid.h"
#include "core/fit/observations.h"

namespace wavefit::core::internal {

/// The outliers of the labelling `grid` holds (the swaps undone); `outlier_threshold` receives
/// the threshold they exceed, m.
std::vector<OutlierSample> FindOutliers(const Observations& observations,
                                        const SampleGrid& grid,
                                        const DataQualityOptions& options,
                                        double* outlier_threshold);

}  // namespace wavefit::core::internal
