// DataQualityJson and DataQualitySummary (core/analysis/data_quality.h): the data-quality
// findings as report.json's section and as the fit's printed lines.

#include <algorithm>
#include <cstdio>

#include "core/analysis/data_quality.h"

namespace wavefit::core {

namespace {

// Frame span [start, end) as JSON: frames, the times of its first and last frame, duration.
void AddSpan(const Observations& observations, int start, int end, nlohmann::ordered_json* entry) {
  (*entry)["start_frame"] = start;
  (*entry)["end_frame"] = end;
  (*entry)["start_time_s"] = observations.times[start];
  (*entry)["end_time_s"] = observations.times[end - 1];
  (*entry)["duration_s"] = (end - start) / observations.rate;
}

}  // namespace

nlohmann::ordered_json DataQualityJson(const kinematics::Model& model,
                                       const Observations& observations,
                                       const DataQuality& quality) {
  using Json = nlohmann::ordered_json;
  const auto& markers = model.markers();
  Json outliers = Json::array();
  for (const OutlierSample& o : quality.outliers) {
    outliers.push_back({{"marker", markers[o.marker].name},
                        {"frame", o.frame},
                        {"time_s", observations.times[o.frame]},
                        {"residual_m", o.residual_m},
                        {"neighbourhood_m", o.neighbourhood_m}});
  }
  Json swaps = Json::array();
  for (const LabelSwap& s : quality.swaps) {
    Json entry = {{"markers", {markers[s.marker_a].name, markers[s.marker_b].name}}};
    AddSpan(observations, s.start, s.end, &entry);
    entry["pass"] = s.pass;
    entry["evidence_frames"] = s.evidence_frames;
    entry["rms_labelled_m"] = s.rms_labelled_m;
    entry["rms_exchanged_m"] = s.rms_exchanged_m;
    entry["residual_drop_m"] = s.rms_labelled_m - s.rms_exchanged_m;
    entry["rigid_samples"] = s.rigid_samples;
    entry["rigid_rms_labelled_m"] = s.rigid_rms_labelled_m;
    entry["rigid_rms_exchanged_m"] = s.rigid_rms_exchanged_m;
    swaps.push_back(entry);
  }
  Json dropouts = Json::array();
  int whole_clip = 0;
  for (const io::MarkerSpan& d : quality.dropouts) {
    Json entry = {{"marker", markers[d.marker].name}};
    AddSpan(observations, d.start, d.end, &entry);
    const bool whole = d.start == 0 && d.end == observations.num_frames();
    whole_clip += whole;
    entry["whole_clip"] = whole;
    dropouts.push_back(entry);
  }
  Json bridged = Json::array();
  long long bridged_frames = 0;
  for (const BridgedInterval& b : quality.bridged) {
    Json entry = {{"dof", model.dof_names()[b.dof]}};
    AddSpan(observations, b.start, b.end, &entry);
    entry["unobserved_frames"] = b.unobserved_frames;
    entry["rank_deficient_frames"] = b.end - b.start - b.unobserved_frames;
    entry["worst_limit_violation"] = b.worst_limit_violation;
    bridged.push_back(entry);
    bridged_frames += b.end - b.start;
  }
  return Json{{"median_residual_m", quality.median_residual_m},
              {"swap_threshold_m", quality.threshold_m},
              {"outlier_threshold_m", quality.outlier_threshold_m},
              {"counts",
               {{"outliers", quality.outliers.size()},
                {"swaps", quality.swaps.size()},
                {"dropouts", quality.dropouts.size()},
                {"whole_clip_dropouts", whole_clip},
                {"bridged_intervals", quality.bridged.size()},
                {"bridged_dof_frames", bridged_frames}}},
              {"outliers", outliers},
              {"swaps", swaps},
              {"dropouts", dropouts},
              {"bridged", bridged}};
}

std::string DataQualitySummary(const kinematics::Model& model,
                               const Observations& observations,
                               const DataQuality& quality) {
  const auto& markers = model.markers();
  const int frames = observations.num_frames();
  char line[256];
  std::string text;
  std::vector<std::string> never_seen;
  for (const io::MarkerSpan& d : quality.dropouts) {
    if (d.start == 0 && d.end == frames) never_seen.push_back(markers[d.marker].name);
  }
  std::vector<int> bridged_frames(model.num_dofs(), 0);
  int bridged_dofs = 0;
  for (const BridgedInterval& b : quality.bridged) {
    bridged_dofs += bridged_frames[b.dof] == 0;
    bridged_frames[b.dof] += b.end - b.start;
  }
  std::snprintf(line, sizeof(line),
                "data quality: %zu outliers, %zu label swaps, %zu dropouts (%zu markers never seen), %d DOFs "
                "bridged by the prior (thresholds: swaps %.1f mm, outliers %.1f mm)\n",
                quality.outliers.size(), quality.swaps.size(), quality.dropouts.size(), never_seen.size(),
                bridged_dofs, quality.threshold_m * 1e3, quality.outlier_threshold_m * 1e3);
  text += line;
  for (size_t i = 0; i < quality.swaps.size() && i < 8; ++i) {
    const LabelSwap& s = quality.swaps[i];
    std::snprintf(line, sizeof(line), "  swap %s <-> %s: %.3f-%.3f s (residual %.1f -> %.1f mm)\n",
                  markers[s.marker_a].name.c_str(), markers[s.marker_b].name.c_str(), observations.times[s.start],
                  observations.times[s.end - 1], s.rms_labelled_m * 1e3, s.rms_exchanged_m * 1e3);
    text += line;
  }
  if (quality.swaps.size() > 8) text += "  ... (" + std::to_string(quality.swaps.size() - 8) + " more swaps)\n";
  if (!quality.outliers.empty()) {
    std::vector<OutlierSample> worst = quality.outliers;
    std::sort(worst.begin(), worst.end(),
              [](const OutlierSample& x, const OutlierSample& y) { return x.residual_m > y.residual_m; });
    std::string list;
    for (size_t i = 0; i < worst.size() && i < 5; ++i) {
      std::snprintf(line, sizeof(line), "%s%s %.0f mm at %.3f s", i == 0 ? "" : ", ",
                    markers[worst[i].marker].name.c_str(), worst[i].residual_m * 1e3, observations.times[worst[i].frame]);
      list += line;
    }
    text += "  worst outliers: " + list + "\n";
  }
  if (!never_seen.empty()) {
    std::string list;
    for (const std::string& name : never_seen) list += (list.empty() ? "" : ", ") + name;
    text += "  never seen (one dropout over the whole clip): " + list + "\n";
  }
  if (bridged_dofs > 0) {
    std::vector<int> order;
    for (int i = 0; i < model.num_dofs(); ++i) {
      if (bridged_frames[i] > 0) order.push_back(i);
    }
    std::sort(order.begin(), order.end(), [&](int x, int y) { return bridged_frames[x] > bridged_frames[y]; });
    std::string list;
    for (size_t i = 0; i < order.size() && i < 5; ++i) {
      std::snprintf(line, sizeof(line), "%s%s %.2f s", i == 0 ? "" : ", ", model.dof_names()[order[i]].c_str(),
                    bridged_frames[order[i]] / observations.rate);
      list += line;
    }
    text += "  most bridged DOFs: " + list + "\n";
  }
  return text;
}

}  // namespace wavefit::core
