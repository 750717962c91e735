#include "core/fit/observations.h"

namespace wavefit::core {

bool MakeObservations(const kinematics::Model& model,
                      const io::MarkerData& data,
                      const io::MarkerMatch& match,
                      Observations* observations,
                      std::string* error) {
  *observations = Observations();
  if (data.num_frames() < 2) {
    *error = data.source + ": the clip has " + std::to_string(data.num_frames()) +
             " frame(s); at least 2 are needed";
    return false;
  }
  if (!(data.rate > 0)) {
    *error = data.source + ": frame rate must be positive";
    return false;
  }
  const int num_markers = static_cast<int>(model.markers().size());
  observations->rate = data.rate;
  observations->num_model_markers = num_markers;
  for (int k = 0; k < data.num_frames(); ++k) {
    observations->times.push_back(data.time(k));
    observations->frame_begin.push_back(static_cast<int>(observations->list.size()));
    for (int j = 0; j < num_markers && j < static_cast<int>(match.model_to_data.size()); ++j) {
      const int column = match.model_to_data[j];
      if (column < 0 || !data.is_visible(k, column)) continue;
      const Eigen::Vector3d& y = data.position(k, column);
      if (!y.allFinite()) continue;
      observations->list.push_back({k, j, y});
    }
  }
  observations->frame_begin.push_back(static_cast<int>(observations->list.size()));
  if (observations->list.empty()) {
    *error = data.source + ": no visible observation of any model marker";
    return false;
  }
  return true;
}

}  // namespace wavefit::core
