#pragma once

// The corruption of a synthetic capture (core/synth/synth.h, stages 1-5 of its file comment): noise,
// label swaps, occlusion gaps, limb dropouts, outliers, each from its own random stream.

#include <nlohmann/json.hpp>

#include "core/synth/synth.h"
#include "kinematics/model.h"

namespace wavefit::core::internal {

/// Corrupts capture->markers in place (from the clean forward-kinematics positions) and records
/// what was done in `description` (noise, gaps, dropouts, outliers, swaps).
void CorruptCapture(const kinematics::Model& model,
                    const SynthOptions& options,
                    SynthCapture* capture,
                    nlohmann::ordered_json* description);

}  // namespace wavefit::core::internal
