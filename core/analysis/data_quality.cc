#include "core/analysis/data_quality.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/analysis/internal/gaps.h"
#include "core/analysis/internal/label_swaps.h"
#include "core/analysis/internal/outliers.h"
#include "core/analysis/internal/sample_grid.h"
#include "core/io/marker_matching.h"
#include "core/io/trc.h"

namespace wavefit::core {

bool DataQualityOptions::IsValid(std::string* error) const {
  std::ostringstream message;
  if (!std::isfinite(min_outlier_m) || min_outlier_m <= 0) {
    message << "min_outlier_m must be finite and > 0, got " << min_outlier_m;
  } else if (!std::isfinite(outlier_factor) || outlier_factor < 0) {
    message << "outlier_factor must be finite and >= 0, got " << outlier_factor;
  } else if (neighbourhood_frames < 1) {
    message << "neighbourhood_frames must be >= 1, got " << neighbourhood_frames;
  } else if (!std::isfinite(pair_radius_m) || pair_radius_m < 0) {
    message << "pair_radius_m must be finite and >= 0, got " << pair_radius_m;
  } else if (min_swap_frames < 1) {
    message << "min_swap_frames must be >= 1, got " << min_swap_frames;
  } else if (!std::isfinite(rank_tolerance) || rank_tolerance < 0 || rank_tolerance >= 1) {
    message << "rank_tolerance must be in [0, 1), got " << rank_tolerance;
  } else if (!std::isfinite(min_dropout_s) || min_dropout_s < 0) {
    message << "min_dropout_s must be finite and >= 0, got " << min_dropout_s;
  } else {
    return true;
  }
  *error = message.str();
  return false;
}

DataQuality AnalyseDataQuality(const kinematics::Model& model,
                               const Observations& observations,
                               const Eigen::MatrixXd& q,
                               const DataQualityOptions& options) {
  using internal::Median;
  DataQuality quality;
  const internal::SampleGrid grid = internal::MakeGrid(model, observations, q);
  std::vector<double> norms;
  norms.reserve(observations.list.size());
  for (size_t i = 0; i < observations.list.size(); ++i) {
    const Observation& o = observations.list[i];
    norms.push_back((o.y_W - grid.predicted[grid.at(o.frame, o.marker)]).norm());
  }
  quality.median_residual_m = Median(norms);
  quality.threshold_m = std::max(options.min_outlier_m, options.outlier_factor * quality.median_residual_m);
  internal::SampleGrid undone;
  quality.swaps = internal::FindSwaps(model, observations, grid, quality.threshold_m, options, &undone);
  quality.outliers = internal::FindOutliers(observations, undone, options, &quality.outlier_threshold_m);
  const int min_frames = std::max(1, static_cast<int>(std::lround(options.min_dropout_s * observations.rate)));
  quality.dropouts = internal::FindDropouts(grid, min_frames);
  quality.bridged = internal::FindBridged(model, observations, q, options);
  return quality;
}

void CleanMarkerData(const DataQuality& quality, const std::vector<int>& model_to_data, io::MarkerData* data) {
  const int m = data->num_markers();
  const int frames = data->num_frames();
  auto index = [m](int k, int marker) { return static_cast<size_t>(k) * m + marker; };
  for (const LabelSwap& s : quality.swaps) {
    const int a = model_to_data[s.marker_a], b = model_to_data[s.marker_b];
    if (a < 0 || b < 0) continue;
    for (int k = s.start; k < s.end && k < frames; ++k) {
      std::swap(data->positions[index(k, a)], data->positions[index(k, b)]);
      std::swap(data->visible[index(k, a)], data->visible[index(k, b)]);
    }
  }
  for (const OutlierSample& o : quality.outliers) {
    const int marker = model_to_data[o.marker];
    if (marker < 0 || o.frame >= frames) continue;
    data->visible[index(o.frame, marker)] = 0;
    data->positions[index(o.frame, marker)].setZero();
  }
}

bool WriteCleanMarkers(const std::string& markers_path,
                       const ObservationLoadOptions& load_options,
                       const kinematics::Model& model,
                       const DataQuality& quality,
                       const std::string& out_path,
                       std::string* error) {
  if (!load_options.IsValid(error)) return false;
  io::MarkerData data;
  if (!io::ReadMarkers(markers_path, &data, error)) return false;
  if (!io::SelectTimeWindow(load_options.start, load_options.end, &data, error)) return false;
  std::vector<std::string> names;
  for (const kinematics::Marker& marker : model.markers()) names.push_back(marker.name);
  io::MarkerMatch match;
  if (!io::MatchMarkers(data, names, load_options.file_to_model, &match, error)) return false;
  CleanMarkerData(quality, match.model_to_data, &data);
  return io::WriteTrc(out_path, data, error);
}

}  // namespace wavefit::core
