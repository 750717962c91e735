#pragma once

// A held-out check of a fit on the user's own capture, without ground truth: seeded spans of
// visible data are hidden, a copy of the capture without them is fitted again (the same
// options and windows as the clip's own fit, which is left unchanged) and by the per-frame IK
// (core/fit/frame_ik.h), and each hidden measurement is compared with the model marker of the
// refit: the fill error, m. The spans are `marker_spans` spans of min_span_s..max_span_s of one
// marker each (uniform length and start, at least 80 % of the span's frames visible, no two on
// the same marker overlapping) and one span of limb_span_s of every marker of one limb
// (kinematics::FindLimbs, kinematics/limbs.h), all hidden in the same copy. Randomness: std::mt19937 seeded
// with `seed`, so a seed gives the same spans on the same capture.

#include <cstdint>
#include <string>
#include <vector>

#include "core/fit/fit_options.h"
#include "core/fit/observations.h"
#include "core/fit/windowed_fit.h"
#include "kinematics/limbs.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct SelfCheckOptions {
  int marker_spans = 5;     ///< Single-marker spans (the whole-limb span comes on top).
  double min_span_s = 0.2;  ///< s
  double max_span_s = 1.0;  ///< s
  bool limb_span = true;
  double limb_span_s = 0.5;  ///< s
  uint32_t seed = 1;

  bool IsValid(std::string* error) const;
};

struct HiddenSpan {
  std::string kind;  ///< "marker" or "limb"
  std::string name;  ///< The marker's or the limb's.
  std::vector<int> markers;
  int first_frame = 0;  ///< Inclusive.
  int last_frame = 0;
  double seconds = 0;  ///< Length, s.
  int samples = 0;     ///< Hidden measurements.
  double fit_rms_m = 0, fit_max_m = 0;  ///< Fill error of the refit batch fit.
  double ik_rms_m = 0, ik_max_m = 0;    ///< Of the per-frame IK.
};

struct SelfCheckResult {
  std::vector<HiddenSpan> spans;
  int samples = 0;
  double fit_rms_m = 0;  ///< Over every hidden measurement.
  double ik_rms_m = 0;
  double seconds = 0;
};

/// The spans to hide (their samples and errors not yet filled). Fewer than asked when the
/// capture has no room for them.
std::vector<HiddenSpan> ChooseHiddenSpans(const kinematics::Model& model,
                                          const Observations& observations,
                                          const SelfCheckOptions& options);

/// The observations without those of the spans.
Observations HideSpans(const Observations& observations, const std::vector<HiddenSpan>& spans);

/// Hides the spans, refits (FitTrajectoryWindowed with `options` and `window_options`; a batch or
/// the sequential method) and solves the per-frame IK, and measures the fill errors.
/// @returns false with a one-line error when nothing could be hidden or a refit fails.
bool RunSelfCheck(const kinematics::Model& model,
                  const Observations& observations,
                  const FitOptions& options,
                  const WindowOptions& window_options,
                  const SelfCheckOptions& check_options,
                  SelfCheckResult* result,
                  std::string* error);

}  // namespace wavefit::core
