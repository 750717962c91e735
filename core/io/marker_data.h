#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace wavefit::io {

/// Labelled optical markers over time, as read from a C3D or TRC file.
///
/// Positions are always in metres, in the file's own lab frame (the C3Ds here are Z-up, the
/// OpenSim TRCs Y-up; no axes are changed). Frames are evenly spaced at `rate`; a frame's time
/// comes from its index, never from a (rounded) time column. Storage is frame-major:
/// element `frame * num_markers() + marker` of `positions` and `visible`.
struct MarkerData {
  std::string source;        ///< Path the data was read from.
  std::string source_units;  ///< "mm", "cm" or "m" as found in the file (positions are metres).
  double rate = 0;           ///< Frames per second.
  /// Time of frame 0 in seconds from the file's first frame: 0 when read, the window start
  /// after SelectTimeWindow.
  double start_time = 0;
  /// Time the file itself gives its first frame, s (TRC: first Time field; C3D: (first frame
  /// number - 1) / rate). Informational; WriteTrc writes times from 0 like OpenSim does.
  double file_first_time = 0;
  std::vector<std::string> names;          ///< Marker labels, trimmed, as in the file.
  std::vector<Eigen::Vector3d> positions;  ///< Metres; [frame * num_markers() + marker].
  std::vector<uint8_t> visible;            ///< Same indexing; 0 = missing (occluded).

  int num_markers() const { return static_cast<int>(names.size()); }
  int num_frames() const {
    return names.empty() ? 0 : static_cast<int>(positions.size() / names.size());
  }
  /// Time of `frame`, s, from the frame index and rate.
  double time(int frame) const { return start_time + frame / rate; }
  /// @pre 0 <= frame < num_frames(), 0 <= marker < num_markers().
  const Eigen::Vector3d& position(int frame, int marker) const {
    return positions[static_cast<size_t>(frame) * names.size() + marker];
  }
  bool is_visible(int frame, int marker) const {
    return visible[static_cast<size_t>(frame) * names.size() + marker] != 0;
  }
  /// Index of the marker labelled exactly `name`, or -1.
  int MarkerIndex(const std::string& name) const;
  /// Resizes positions/visible to `frames` x num_markers(), all missing (zero, invisible).
  void Resize(int frames);
};

/// Reads a .c3d or .trc file (extension compared case-insensitively; other extensions are
/// recognised by content: a C3D header's 0x50 key byte, or a TRC's "PathFileType" line).
/// @returns false with a one-line `error` naming the file and the problem.
bool ReadMarkers(const std::string& path, MarkerData* data, std::string* error);

/// Keeps the frames whose time lies in [start, end] (seconds on the same clock as
/// MarkerData::time, i.e. from the file's first frame; a small tolerance of 1e-6 frame absorbs
/// rounding). `end` < 0 means to the last frame. Updates start_time.
/// @returns false with `error` naming data->source when start/end are not finite, start < 0,
/// end < start, or no frame falls in the window.
bool SelectTimeWindow(double start, double end, MarkerData* data, std::string* error);

/// Per-marker occlusion statistics (for summaries).
struct MarkerGapStats {
  int missing_frames = 0;  ///< Frames in which the marker is not visible.
  int longest_gap = 0;     ///< Longest run of consecutive missing frames.
  int num_gaps = 0;        ///< Runs of missing frames (leading and trailing runs included).
  int interior_gaps = 0;   ///< Runs with a visible frame both before and after.
};
MarkerGapStats ComputeGapStats(const MarkerData& data, int marker);

/// Metres per unit for "mm", "cm", "m" (and the spelled-out forms, any case); 0 if unknown.
/// `canonical` (optional) receives "mm", "cm" or "m".
double UnitsToMetres(const std::string& units, std::string* canonical = nullptr);

}  // namespace wavefit::io
