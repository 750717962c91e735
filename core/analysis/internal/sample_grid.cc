#include "core/analysis/internal/sample_grid.h"

#include <algorithm>

#include "kinematics/forward_kinematics.h"

namespace wavefit::core::internal {

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  return values[middle];
}

SampleGrid MakeGrid(const kinematics::Model& model, const Observations& observations, const Eigen::MatrixXd& q) {
  SampleGrid grid;
  grid.frames = observations.num_frames();
  grid.markers = model.num_markers();
  grid.observation.assign(static_cast<size_t>(grid.frames) * grid.markers, -1);
  grid.predicted.resize(grid.observation.size());
  for (size_t i = 0; i < observations.list.size(); ++i) {
    const Observation& o = observations.list[i];
    grid.observation[grid.at(o.frame, o.marker)] = static_cast<int>(i);
  }
  std::vector<Eigen::Vector3d> p_WM;
  for (int k = 0; k < grid.frames; ++k) {
    kinematics::MarkerPositions(model, q.row(k).transpose(), &p_WM);
    std::copy(p_WM.begin(), p_WM.end(), grid.predicted.begin() + grid.at(k, 0));
  }
  return grid;
}

}  // namespace wavefit::core::internal
