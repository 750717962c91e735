#pragma once

#include <string>
#include <vector>

#include "core/io/marker_data.h"

namespace wavefit::io {

/// What a C3D file's header and parameter section say about its layout (for tests and
/// summaries; ReadC3d needs none of it).
struct C3dInfo {
  int processor = 0;           ///< 84 Intel, 85 DEC (VAX floats), 86 MIPS/SGI (big-endian).
  bool float_storage = false;  ///< POINT:SCALE < 0: floats; else int16 * POINT:SCALE.
  double point_scale = 0;      ///< POINT:SCALE as stored.
  long long first_frame = 0;   ///< 1-based number of the first frame (header or TRIAL:ACTUAL_START_FIELD).
  long long last_frame = 0;    ///< Number of the last frame.
  int num_points = 0;          ///< 3D points stored per frame (before duplicate labels are dropped).
  long long analog_per_frame = 0;  ///< Analog samples (all channels) stored per 3D frame, skipped.
  long long data_start_block = 0;  ///< 1-based 512-byte block where the 3D/analog data begin.
};

/// Reads the 3D points of a C3D file (c3d.org format: 512-byte header, parameter section, data).
/// Handles Intel, DEC and MIPS processor types, integer and float storage, POINT:LABELS plus
/// LABELS2..., POINT:UNITS (mm, cm, m), POINT:RATE, POINT:DATA_START, more than 65535 frames
/// (TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD) and interleaved analog samples (skipped).
/// A point is missing when its residual is negative, its coordinates are all zero (Qualisys
/// writes residual +65535 with zeros) or not finite. Labels are trimmed; a repeated label keeps
/// its first point and adds a warning; empty labels become "Point<N>" (1-based).
/// `warnings` (optional) receives one line per oddity that did not stop the read.
/// @returns false with a one-line `error` naming the file and the problem.
bool ReadC3d(const std::string& path,
             MarkerData* data,
             std::string* error,
             std::vector<std::string>* warnings = nullptr);

/// As ReadC3d, from the file's bytes in memory; `name` is used in messages and as data->source.
/// `info` (optional) receives the layout.
bool ParseC3d(const std::string& bytes,
              const std::string& name,
              MarkerData* data,
              std::string* error,
              std::vector<std::string>* warnings = nullptr,
              C3dInfo* info = nullptr);

}  // namespace wavefit::io
