#pragma once

// Model-free checks of a capture: the spans where a marker is missing (dropouts) and the samples
// that leave the marker's own smooth path (jumps: ghost markers, single-frame spikes, the steps
// where two labels start or stop being swapped). Needs no model, so any capture can be checked
// before it is fitted (`wavefit markers`); core/analysis/data_quality.h adds the model's view.

#include <vector>

#include "core/io/marker_data.h"

namespace wavefit::io {

/// Frames [start, end) of one marker (end exclusive).
struct MarkerSpan {
  int marker = -1;
  int start = 0;
  int end = 0;
};

/// A sample far from the midpoint of its two neighbouring samples of the same marker.
struct MarkerJump {
  int marker = -1;
  int frame = 0;
  /// |y_k - (y_{k-1} + y_{k+1}) / 2|, m: about the spike's size for a one-frame spike, half the
  /// step for a step.
  double size_m = 0;
};

struct MarkerQualityOptions {
  /// Missing runs shorter than this are not listed as dropouts, s (0: every run).
  double min_dropout_s = 0.1;
  /// A jump is at least this far from its neighbours' midpoint, m ...
  double min_jump_m = 0.02;
  /// ... and at least this many times the median of that distance over the marker's samples
  /// (its noise and the curvature of its path, which grow with speed and frame spacing).
  double jump_scale_factor = 10.0;

  /// @returns false with `error` naming the field when a value is negative or not finite.
  bool IsValid(std::string* error) const;
};

struct MarkerQuality {
  std::vector<MarkerSpan> dropouts;  ///< By marker, then start frame.
  std::vector<MarkerJump> jumps;     ///< By marker, then frame.
};

/// The runs of frames where `visible` (one flag per frame) is false, in frame order, those of at
/// least `min_frames` frames (>= 1). `marker` is copied into each span.
std::vector<MarkerSpan> MissingRuns(const std::vector<bool>& visible, int marker, int min_frames);

/// The model-free check of every marker of `data` (see the file comment).
/// @pre options.IsValid().
MarkerQuality AnalyseMarkerQuality(const MarkerData& data, const MarkerQualityOptions& options);

}  // namespace wavefit::io
