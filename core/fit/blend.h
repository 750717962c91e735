#pragma once

// The seam blend of the windowed fit (BlendedTrajectory, core/fit/trajectory.h): on a blend span
// [a, b] between windows i and i + 1, q = (1 - w) q_i + w q_(i+1) with
// w(x) = 10 x^3 - 15 x^4 + 6 x^5, x = (t - a) / (b - a) clamped to [0, 1]. Times in seconds.

#include <array>
#include <utility>
#include <vector>

namespace wavefit::core {

/// w at time t on the span [a, b] (a < b) and its first two time derivatives (per s, per s^2).
std::array<double, 3> BlendWeights(double t, double a, double b);

/// The weight of window `window` of a BlendedTrajectory with seams `blends` at time t: 1 where
/// the window is alone, 0 outside it, w or 1 - w on its seams. 0 <= window <= blends.size().
double WindowWeight(const std::vector<std::pair<double, double>>& blends, int window, double t);

}  // namespace wavefit::core
