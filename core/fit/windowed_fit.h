#pragma once

// Windowed fitting of long captures: the clip is cut into overlapping time windows,
// each fitted by FitTrajectory exactly as a short clip would be (same method, adaptive loop and
// residual plug-ins, built only from the window's observations), and the windows are stitched
// into one BlendedTrajectory by a quintic blend over each overlap, which makes the
// result exactly C^2 (core/fit/trajectory.h). Memory is that of one window's solve plus the compact
// observations of the clip; time per frame is that of a window-length clip.
//
// Layout: with clip length D, window W and overlap O (0 < O < W / 2), n = ceil((D - O) / (W - O))
// windows of equal length step + O, step = (D - O) / n, start at start + i * step; each holds
// the frames inside its span. The seam between windows i and i + 1 blends over their common
// frames' time span. n = 1 (D <= W, or W = 0) is a plain FitTrajectory.

#include <functional>
#include <string>
#include <vector>

#include "core/fit/fit.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// One window of a windowed fit.
struct WindowSummary {
  int index = 0;            ///< 0-based
  int first_frame = 0;      ///< Frames of the clip in the window, inclusive.
  int last_frame = 0;
  double start_time = 0;    ///< s
  double end_time = 0;      ///< s
  int rounds = 0;
  int iterations = 0;
  int functions = 0;        ///< Active basis functions at the end.
  double marker_rms_m = 0;  ///< The window's own fit over its frames.
  double seconds = 0;
};

struct WindowOptions {
  /// Window length, s; clips no longer than this (and any clip when 0) are fitted as one window.
  /// 10 s by measurement: the CPU per frame stays flat with clip length and the peak memory is
  /// that of one 10 s solve; shorter windows cost more seams (a 60 s clip in 5 s windows fitted
  /// 8 % worse in joint angles, with 12 % more CPU) and more overlap (tools/bench/README.md, Long clips).
  double window_seconds = 10;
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
/// (RefinementOptions::tolerance_m <= 0) is derived once from the whole clip's noise, so every window
/// refines against the same threshold; each window's base rotation starts on the branch of
/// the whole clip's rigid-fit unwrapping, so windows solve independently, FitOptions::solver.num_threads
/// at a time. FitOptions::compute_jacobian needs a single window. `windows` receives one entry per window
/// (empty for a clip fitted as one); result->rounds holds every window's rounds in order.
/// @returns false with a one-line error as FitTrajectory, naming the window.
bool FitTrajectoryWindowed(const kinematics::Model& model,
                           const Observations& observations,
                           const FitOptions& options,
                           const WindowOptions& window_options,
                           FitResult* result,
                           std::vector<WindowSummary>* windows,
                           std::string* error);

}  // namespace wavefit::core
