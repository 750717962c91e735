#pragma once

// The figures of a replay (tools/replay/replay.h) as a few lines for people and as JSON.

#include <string>

#include "tools/replay/replay.h"

namespace wavefit::replay {

/// A few lines, units in the text (mm, cm, deg).
std::string ReplaySummary(const ReplayReport& report, const ReplayOptions& options);

/// The same figures as a JSON object, field names carrying the units ("max_mm"), with the two
/// input paths.
std::string ReplayJson(const ReplayReport& report,
                       const ReplayOptions& options,
                       const std::string& mjcf_path,
                       const std::string& motion_path);

/// Writes ReplayJson atomically (core/io/atomic_file.h). @returns false with a one-line error
/// naming `path`.
bool WriteReplayJson(const std::string& path,
                     const ReplayReport& report,
                     const ReplayOptions& options,
                     const std::string& mjcf_path,
                     const std::string& motion_path,
                     std::string* error);

}  // namespace wavefit::replay
