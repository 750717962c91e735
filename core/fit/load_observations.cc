#include "core/fit/load_observations.h"

#include <cmath>
#include <sstream>

#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"

namespace wavefit::core {

bool ObservationLoadOptions::IsValid(std::string* error) const {
  std::ostringstream message;
  if (!std::isfinite(start) || start < 0) {
    message << "start must be finite and >= 0 s, got " << start;
  } else if (!std::isfinite(end)) {
    message << "end must be finite (negative: to the last frame), got " << end;
  } else if (end >= 0 && end < start) {
    message << "end " << end << " s is before start " << start << " s";
  } else {
    return true;
  }
  *error = message.str();
  return false;
}

bool LoadObservations(const std::string& path,
                      const ObservationLoadOptions& options,
                      const kinematics::Model& model,
                      Observations* observations,
                      ObservationLoadReport* report,
                      std::string* error) {
  if (!options.IsValid(error)) return false;
  io::MarkerData data;
  if (!io::ReadMarkers(path, &data, error)) return false;
  if (!io::SelectTimeWindow(options.start, options.end, &data, error)) return false;
  std::vector<std::string> names;
  for (const kinematics::Marker& marker : model.markers()) names.push_back(marker.name);
  io::MarkerMatch match;
  if (!io::MatchMarkers(data, names, options.file_to_model, &match, error)) return false;
  if (report != nullptr) {
    report->unmatched_labels = match.unmatched_labels;
    report->missing_markers = match.missing_markers;
  }
  return MakeObservations(model, data, match, observations, error);
}

}  // namespace wavefit::core
