#pragma once

// Windowed fitting of long captures (issue 9): the clip is cut into overlapping time windows,
// each fitted by FitTrajectory exactly as a short clip would be (same method, adaptive loop and
// residual plug-ins, built only from the window's observations), and the windows are stitched
// into one Trajectory of Kind::kWindows by a quintic blend over each overlap, which makes the
// result exactly C^2 (core/trajectory.h). Memory is that of one window's solve plus the compact
// observations of the clip; time per frame is that of a window-length clip.
//
// Layout: with clip length D, window W and overlap O (0 < O < W / 2), n = ceil((D - O) / (W - O))
// windows of equal length step + O, step = (D - O) / n, start at start + i * step; each holds
// the frames inside its span. The seam between windows i and i + 1 blends over their common
// frames' time span. n = 1 (D <= W, or W = 0) is a plain FitTrajectory.

#include <functional>
#include <string>
#include <vector>

#include "core/fit.h"
#include "core/observations.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct WindowOptions {
  /// Window length, s; clips no longer than this (and any clip when 0) are fitted as one window.
  /// 5 s by measurement (tools/bench_long.sh, 120 Hz): a 20 s clip in 5 s windows cost 1.28x the
  /// CPU per frame of a 5 s clip and peaked at 434 MB; a 60 s clip in 10 s windows cost 4-5x
  /// the CPU per frame and peaked at 1.2 GB (measured before windows over 5 s got more basis
  /// levels, FitOptions::coarse_level). A 10-minute 120 Hz clip in 5 s windows: 1.12x the 5 s
  /// clip's CPU per frame, peak 548 MB (README, Performance).
  double window_seconds = 5;
  /// Overlap of neighbouring windows, s: the blend span of each seam. 0 < overlap < window / 2.
  double overlap_seconds = 1;
  /// Called after each window is solved, with the number of windows and an estimate of the
  /// seconds left (from the time per frame so far).
  std::function<void(const WindowSummary&, int num_windows, double seconds_left)> on_window;

  bool IsValid(std::string* error) const;
};

/// The frame ranges [first, last] (inclusive) of the windows for a clip, in time order.
std::vector<std::pair<int, int>> PlanWindows(const Observations& observations, const WindowOptions& options);

/// The observations of frames [first, last], renumbered from 0 (times, rate and marker count
/// kept).
Observations SliceObservations(const Observations& observations, int first, int last);

/// FitTrajectory over windows, stitched (see the file comment). The default tolerance
/// (FitOptions::tolerance_mm <= 0) is derived once from the whole clip's noise, so every window
/// refines against the same threshold; each window's base rotation is unwrapped from the
/// previous window's. FitOptions::dump_jacobian needs a single window.
/// @returns false with a one-line error as FitTrajectory, naming the window.
bool FitTrajectoryWindowed(const kinematics::Model& model,
                           const Observations& observations,
                           const FitOptions& options,
                           const WindowOptions& window_options,
                           FitResult* result,
                           std::string* error);

}  // namespace wavefit::core
