#include "core/analysis/internal/outliers.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wavefit::core::internal {

std::vector<OutlierSample> FindOutliers(const Observations& observations,
                                        const SampleGrid& grid,
                                        const DataQualityOptions& options,
                                        double* outlier_threshold) {
  // The residual of each sample against the marker it belongs to once the swaps are undone
  // (`grid` holds that labelling).
  std::vector<Eigen::Vector3d> residual(grid.observation.size(), Eigen::Vector3d::Zero());
  std::vector<bool> valid(grid.observation.size(), false);
  std::vector<Eigen::Vector3d> position(grid.observation.size(), Eigen::Vector3d::Zero());
  for (int k = 0; k < grid.frames; ++k) {
    for (int j = 0; j < grid.markers; ++j) {
      const int o = grid.observation[grid.at(k, j)];
      if (o < 0) continue;
      const size_t target = grid.at(k, j);
      position[target] = observations.list[o].y_W;
      residual[target] = observations.list[o].y_W - grid.predicted[target];
      valid[target] = true;
    }
  }
  // How far each sample is from its own path, interpolated from its neighbours (cubic from two
  // on each side, else the midpoint of one on each side, else extrapolated linearly from two on
  // one side): a fit that misses a fast movement, or a clip's poorly held ends, leaves large
  // residuals on samples that lie on a smooth path.
  auto off_path = [&](int k, int j) {
    auto ok = [&](int f) { return f >= 0 && f < grid.frames && valid[grid.at(f, j)]; };
    auto y = [&](int f) -> const Eigen::Vector3d& { return position[grid.at(f, j)]; };
    if (!ok(k - 1) || !ok(k + 1)) {
      // At a gap or the clip's ends, extrapolated from one side.
      if (ok(k - 1) && ok(k - 2)) return (y(k) - (2 * y(k - 1) - y(k - 2))).norm();
      if (ok(k + 1) && ok(k + 2)) return (y(k) - (2 * y(k + 1) - y(k + 2))).norm();
      return std::numeric_limits<double>::infinity();
    }
    if (ok(k - 2) && ok(k + 2)) {
      return (y(k) - (-y(k - 2) + 4 * y(k - 1) + 4 * y(k + 1) - y(k + 2)) / 6).norm();
    }
    return (y(k) - 0.5 * (y(k - 1) + y(k + 1))).norm();
  };
  // Each sample's distance from the median residual of its neighbours.
  const int w = options.neighbourhood_frames;
  std::vector<double> deviation(grid.observation.size(), -1.0);
  std::vector<double> deviations;
  std::vector<double> component[3];
  for (int k = 0; k < grid.frames; ++k) {
    for (int j = 0; j < grid.markers; ++j) {
      const size_t i = grid.at(k, j);
      if (!valid[i]) continue;
      for (auto& c : component) c.clear();
      for (int f = std::max(0, k - w); f <= std::min(grid.frames - 1, k + w); ++f) {
        if (f == k || !valid[grid.at(f, j)]) continue;
        for (int c = 0; c < 3; ++c) component[c].push_back(residual[grid.at(f, j)][c]);
      }
      Eigen::Vector3d median = Eigen::Vector3d::Zero();
      if (component[0].size() >= 2) {
        for (int c = 0; c < 3; ++c) median[c] = Median(component[c]);
      }
      deviation[i] = (residual[i] - median).norm();
      deviations.push_back(deviation[i]);
    }
  }
  // A model that does not match the performer leaves residuals that are large but steady: the
  // threshold of an outlier comes from how far samples stray from their neighbours.
  *outlier_threshold = std::max(options.min_outlier_m, options.outlier_factor * Median(deviations));
  std::vector<OutlierSample> outliers;
  for (int k = 0; k < grid.frames; ++k) {
    for (int j = 0; j < grid.markers; ++j) {
      const size_t i = grid.at(k, j);
      if (!valid[i] || residual[i].norm() <= *outlier_threshold || deviation[i] <= *outlier_threshold) continue;
      if (off_path(k, j) <= *outlier_threshold) continue;
      outliers.push_back({j, k, residual[i].norm(), deviation[i]});
    }
  }
  return outliers;
}

}  // namespace wavefit::core::internal
