#pragma once

// Observations from a capture file: read the .c3d/.trc, keep a time window, match the file's
// labels to the model's markers (renamed through an optional map) and collect the visible
// measurements (core/fit/observations.h). The steps are io::ReadMarkers, io::SelectTimeWindow,
// io::MatchMarkers and MakeObservations; this is the one call a library user makes.

#include <map>
#include <string>
#include <vector>

#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct ObservationLoadOptions {
  /// Time window [start, end], seconds from the file's first frame; end < 0: to the last frame.
  double start = 0.0;
  double end = -1.0;
  /// File label -> model marker renaming (io::ReadMarkerMap reads one from a CSV); labels not
  /// listed keep their name. See io::MatchMarkers for how labels then match markers.
  std::map<std::string, std::string> file_to_model;

  /// @returns false with `error` naming the field: start or end not finite, start < 0,
  /// 0 <= end < start.
  bool IsValid(std::string* error) const;
};

/// What matching found, for the caller to report: neither is an error.
struct ObservationLoadReport {
  std::vector<std::string> unmatched_labels;  ///< File labels no model marker took (file order).
  std::vector<std::string> missing_markers;   ///< Model markers absent from the file (model order).
};

/// Reads the capture `path` and fills `*observations` with the visible measurements of the
/// model's markers in the window. `report` (may be null) is filled once the labels are matched,
/// so it is there for the caller to print even when a later step fails.
/// @returns false with a one-line `error`: invalid options (naming the field), or naming `path`:
/// unreadable or corrupt file, no frame in the window, no model marker among the labels, fewer
/// than 2 frames, no visible observation.
bool LoadObservations(const std::string& path,
                      const ObservationLoadOptions& options,
                      const kinematics::Model& model,
                      Observations* observations,
                      ObservationLoadReport* report,
                      std::string* error);

}  // namespace wavefit::core
