#include "core/fit/blend.h"

#include <algorithm>

namespace wavefit::core {

std::array<double, 3> BlendWeights(double t, double a, double b) {
  const double length = b - a;
  const double x = std::clamp((t - a) / length, 0.0, 1.0);
  return {x * x * x * (10 + x * (-15 + 6 * x)),
          30 * x * x * (1 - x) * (1 - x) / length,
          60 * x * (1 - x) * (1 - 2 * x) / (length * length)};
}

double WindowWeight(const std::vector<std::pair<double, double>>& blends, int window, double t) {
  const int n = static_cast<int>(blends.size()) + 1;
  double weight = 1;
  if (window > 0) weight *= BlendWeights(t, blends[window - 1].first, blends[window - 1].second)[0];
  if (window + 1 < n) weight *= 1 - BlendWeights(t, blends[window].first, blends[window].second)[0];
  return weight;
}

}  // namespace wavefit::core
