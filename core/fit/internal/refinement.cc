#include "core/fit/internal/refinement.h"

#include <cmath>
#include <map>

namespace wavefit::core::internal {

std::vector<int> FunctionsPerLevel(const basis::MultiresolutionBasis& basis) {
  std::vector<int> counts(1 + basis.max_level() - basis.coarse_level(), 0);
  for (const auto& id : basis.active()) {
    counts[id.is_wavelet ? 1 + id.level - basis.coarse_level() : 0]++;
  }
  while (counts.size() > 1 && counts.back() == 0) counts.pop_back();
  return counts;
}

FunctionKey KeyOf(const basis::FunctionId& id) { return {id.is_wavelet, id.level, id.index}; }

Eigen::MatrixXd Remap(const std::vector<basis::FunctionId>& old_active,
                      const Eigen::MatrixXd& old_coefficients,
                      const basis::MultiresolutionBasis& basis) {
  std::map<FunctionKey, int> old_rows;
  for (size_t a = 0; a < old_active.size(); ++a)
    old_rows[KeyOf(old_active[a])] = static_cast<int>(a);
  Eigen::MatrixXd coefficients = Eigen::MatrixXd::Zero(basis.num_active(), old_coefficients.cols());
  for (int a = 0; a < basis.num_active(); ++a) {
    const auto it = old_rows.find(KeyOf(basis.active()[a]));
    if (it != old_rows.end()) coefficients.row(a) = old_coefficients.row(it->second);
  }
  return coefficients;
}

int AddWaveletsWherePoor(const std::vector<bool>& poor,
                         const std::set<FunctionKey>& banned,
                         const std::vector<double>& frame_s,
                         basis::MultiresolutionBasis* basis,
                         std::vector<bool>* refined) {
  const int frames = static_cast<int>(poor.size());
  refined->assign(frames, false);
  int added = 0;
  for (int k = 0; k < frames;) {
    if (!poor[k]) {
      ++k;
      continue;
    }
    int end = k;
    while (end + 1 < frames && poor[end + 1]) ++end;
    for (int level = basis->coarse_level(); level < basis->max_level(); ++level) {
      // Centres of level-j wavelets are about 2^-j apart: a window one spacing wider on each
      // side always holds one, however short the bad interval.
      const double half_spacing = 1.0 / (1 << level);
      int added_here = 0;
      for (int index : basis->WaveletsCenteredIn(
               level, frame_s[k] - half_spacing, frame_s[end] + half_spacing)) {
        if (basis->ActiveIndex(level, index) >= 0 || banned.count({true, level, index})) continue;
        if (basis->AddWavelet(level, index)) ++added_here;
      }
      if (added_here > 0) {
        added += added_here;
        for (int i = k; i <= end; ++i) (*refined)[i] = true;
        break;
      }
    }
    k = end + 1;
  }
  return added;
}

int CompleteLevels(const std::set<FunctionKey>& banned, basis::MultiresolutionBasis* basis) {
  const std::vector<int> counts = FunctionsPerLevel(*basis);
  int added = 0;
  for (size_t i = 1; i < counts.size(); ++i) {
    const int level = basis->coarse_level() + static_cast<int>(i) - 1;
    const int size = 1 << level;  // wavelets of level j
    if (counts[i] == size || 2 * counts[i] < size) continue;
    bool any_banned = false;
    for (int index = 0; index < size && !any_banned; ++index) any_banned = banned.count({true, level, index}) > 0;
    if (any_banned) continue;
    added += basis->AddLevel(level);
  }
  return added;
}

// The IK floor: a level too coarse for a periodic motion (a running stride) gains nothing until a
// finer one resolves it, so a frame far worse than the IK's is missing resolution, not stalled.
void MarkStalled(const std::vector<double>& per_frame_rms,
                 const std::vector<double>& previous_rms,
                 const std::vector<bool>& refined,
                 const std::vector<double>& floor,
                 double min_improvement,
                 std::vector<bool>* stalled) {
  if (previous_rms.empty()) return;
  for (size_t k = 0; k < per_frame_rms.size(); ++k) {
    if (!refined[k] || per_frame_rms[k] <= (1 - min_improvement) * previous_rms[k]) continue;
    if (!floor.empty() && per_frame_rms[k] > 2 * floor[k]) continue;
    (*stalled)[k] = true;
  }
}

int LevelForKnotSpacing(double duration) {
  const double intervals = duration / (5.0 / 64);
  if (!(intervals > 1)) return 0;
  return std::min(12, static_cast<int>(std::ceil(std::log2(intervals) - 1e-12)));
}

int LevelShift(double duration) {
  return duration > 5.0 + 1e-9 ? static_cast<int>(std::ceil(std::log2(duration / 5.0) - 1e-12)) : 0;
}

}  // namespace wavefit::core::internal
