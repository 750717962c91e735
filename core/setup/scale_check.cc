#include "core/setup/scale_check.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace wavefit::core {

namespace {

double Median(std::vector<double> values) {
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

}  // namespace

std::vector<SegmentScale> CompareMarkerDistances(const kinematics::Model& model,
                                                 const Observations& observations,
                                                 double min_distance_m) {
  const auto& markers = model.markers();
  // The pairs on one body far enough apart that millimetres of skin motion do not dominate.
  std::map<std::pair<int, int>, std::vector<double>> measured;
  for (size_t a = 0; a < markers.size(); ++a) {
    for (size_t b = a + 1; b < markers.size(); ++b) {
      if (markers[a].body != markers[b].body) continue;
      if ((markers[a].p_BM - markers[b].p_BM).norm() < min_distance_m) continue;
      measured[{static_cast<int>(a), static_cast<int>(b)}];
    }
  }
  std::vector<const Observation*> seen(markers.size(), nullptr);
  for (int k = 0; k < observations.num_frames(); ++k) {
    std::fill(seen.begin(), seen.end(), nullptr);
    for (int i = observations.frame_begin[k]; i < observations.frame_begin[k + 1]; ++i) {
      seen[observations.list[i].marker] = &observations.list[i];
    }
    for (auto& [pair, distances] : measured) {
      if (seen[pair.first] != nullptr && seen[pair.second] != nullptr) {
        distances.push_back((seen[pair.first]->y_W - seen[pair.second]->y_W).norm());
      }
    }
  }
  std::map<int, std::vector<double>> ratios;  // by body
  for (const auto& [pair, distances] : measured) {
    if (distances.size() < 10) continue;
    const double model_distance = (markers[pair.first].p_BM - markers[pair.second].p_BM).norm();
    ratios[markers[pair.first].body].push_back(Median(distances) / model_distance);
  }
  std::vector<SegmentScale> segments;
  for (const auto& [body, values] : ratios) {
    segments.push_back({model.body(body).name, static_cast<int>(values.size()), Median(values)});
  }
  return segments;
}

bool IsBadlyScaled(const std::vector<SegmentScale>& segments, double typical, double single) {
  if (segments.empty()) return false;
  std::vector<double> offsets;
  for (const SegmentScale& segment : segments) offsets.push_back(std::abs(std::log(segment.ratio)));
  const double worst = *std::max_element(offsets.begin(), offsets.end());
  return Median(offsets) > std::log(1 + typical) || worst > std::log(1 + single);
}

std::vector<SegmentScale> BadlyScaledSegments(const std::vector<SegmentScale>& segments,
                                              double tolerance) {
  std::vector<SegmentScale> bad;
  for (const SegmentScale& segment : segments) {
    if (std::abs(segment.ratio - 1) > tolerance) bad.push_back(segment);
  }
  std::sort(bad.begin(), bad.end(), [](const SegmentScale& a, const SegmentScale& b) {
    return std::abs(std::log(a.ratio)) > std::abs(std::log(b.ratio));
  });
  return bad;
}

}  // namespace wavefit::core
