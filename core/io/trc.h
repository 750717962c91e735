#pragma once

#include <string>

#include "core/io/marker_data.h"

namespace wavefit::io {

/// Reads an OpenSim TRC file: "PathFileType" line, a header-name line and its values
/// (DataRate, NumFrames, NumMarkers, Units, ... matched by name), the marker-name row (either
/// layout: empty fields are dropped, so "Time\tA\t\t\tB" and "Time\t\tA\t\tB" both work), the
/// X1/Y1/Z1 row, optional blank lines, then one row per frame: Frame#, Time, x y z per marker.
/// Blank fields and NaN mark a missing marker; trailing tabs and CRLF are accepted. Frame times
/// come from the row index and DataRate (the Time column is often rounded); the first Time is
/// kept in file_first_time.
/// @returns false with a one-line `error` "PATH:LINE: ..." naming the problem (bad header, NaN
/// rate, unknown units, wrong column count, fewer rows than NumFrames, unparsable number).
bool ReadTrc(const std::string& path, MarkerData* data, std::string* error);

/// As ReadTrc, from the file's text in memory; `name` is used in messages and as data->source.
bool ParseTrc(const std::string& text, const std::string& name, MarkerData* data, std::string* error);

/// The TRC text WriteTrc writes: OpenSim's own layout (PathFileType 4, header, "Frame#\tTime\tA\t\t\t"
/// name row, X1/Y1/Z1 row, a blank line, then rows), millimetres with 6 decimals, NaN for
/// missing markers, Time = data.time(k) with 9 significant digits. `file_name` goes on line 1.
std::string FormatTrc(const MarkerData& data, const std::string& file_name);

/// Writes `data` as a TRC file (see FormatTrc), atomically. @returns false with `error` naming
/// the path when it cannot be written or the data are empty or have a non-positive rate.
bool WriteTrc(const std::string& path, const MarkerData& data, std::string* error);

}  // namespace wavefit::io
