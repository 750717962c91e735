#include "core/synth/internal/synth_corruption.h"

#include <algorithm>
#include <cmath>

#include "core/synth/internal/synth_random.h"
#include "kinematics/limbs.h"

namespace wavefit::core::internal {

namespace {

using Json = nlohmann::ordered_json;

size_t Index(const io::MarkerData& data, int f, int m) { return static_cast<size_t>(f) * data.num_markers() + m; }

// 1. Noise: N(0, noise_mm) on every coordinate. @returns the measured RMS per coordinate, mm.
double AddNoise(const SynthOptions& options, io::MarkerData* data) {
  double sum_squares = 0;
  if (options.noise_mm > 0) {
    Random random(options.seed, kNoise);
    const double sd = options.noise_mm * 1e-3;
    for (Eigen::Vector3d& p : data->positions) {
      for (int c = 0; c < 3; ++c) {
        const double e = sd * random.Normal();
        p[c] += e;
        sum_squares += e * e;
      }
    }
  }
  const int frames = data->num_frames();
  return frames > 0 ? 1e3 * std::sqrt(sum_squares / (3.0 * frames * data->num_markers())) : 0.0;
}

// 2. Label swaps: a random marker and the one nearest it (in the clean positions) exchanged over
// swap_s.
Json SwapLabels(const SynthOptions& options, const std::vector<Eigen::Vector3d>& clean, io::MarkerData* data) {
  Json swaps = Json::array();
  const int frames = data->num_frames(), num_markers = data->num_markers();
  if (!(options.label_swaps > 0 && num_markers >= 2)) return swaps;
  Random random(options.seed, kSwaps);
  const int length = std::min(frames, std::max(1, static_cast<int>(std::lround(options.swap_s * data->rate))));
  for (int s = 0; s < options.label_swaps; ++s) {
    const int start = random.Index(frames - length + 1);
    const int a = random.Index(num_markers);
    const int middle = start + length / 2;
    int b = -1;
    double best = 0;
    for (int m = 0; m < num_markers; ++m) {
      if (m == a) continue;
      const double distance = (clean[Index(*data, middle, m)] - clean[Index(*data, middle, a)]).norm();
      if (b < 0 || distance < best) b = m, best = distance;
    }
    for (int f = start; f < start + length; ++f)
      std::swap(data->positions[Index(*data, f, a)], data->positions[Index(*data, f, b)]);
    swaps.push_back({{"markers", {data->names[a], data->names[b]}},
                     {"start", start},
                     {"end", start + length},
                     {"distance_m", best}});
  }
  return swaps;
}

// 3. Occlusion gaps: alternating visible Exp(rate / occlusion_rate frames) and gap
// Exp(gap_mean_s * rate frames, at least 1) runs. @returns the gaps by marker; `num_gaps`
// receives their count.
Json AddGaps(const SynthOptions& options, io::MarkerData* data, int* num_gaps) {
  Json gaps = Json::object();
  *num_gaps = 0;
  if (!(options.occlusion_rate > 0)) return gaps;
  const int frames = data->num_frames();
  const double rate = data->rate;
  Random random(options.seed, kGaps);
  for (int m = 0; m < data->num_markers(); ++m) {
    Json list = Json::array();
    double cursor = 0;  // frames
    while (true) {
      cursor += random.Exponential(rate / options.occlusion_rate);
      const double length_frames = random.Exponential(options.gap_mean_s * rate);
      if (cursor >= frames) break;
      const int start = static_cast<int>(std::floor(cursor));
      const int length = std::max(1, static_cast<int>(std::lround(std::min(length_frames, 1e9))));
      const int end = static_cast<int>(std::min<long long>(frames, static_cast<long long>(start) + length));
      for (int f = start; f < end; ++f) data->visible[Index(*data, f, m)] = 0;
      list.push_back({start, end});
      ++*num_gaps;
      cursor = end;
    }
    gaps[data->names[m]] = std::move(list);
  }
  return gaps;
}

// 4. Whole-limb dropouts: every marker of a random limb hidden over dropout_s.
Json DropLimbs(const kinematics::Model& model, const SynthOptions& options, io::MarkerData* data) {
  Json dropouts = Json::array();
  if (!(options.limb_dropouts > 0)) return dropouts;
  std::vector<kinematics::Limb> limbs;
  for (auto& limb : kinematics::FindLimbs(model)) {
    if (!limb.markers.empty()) limbs.push_back(std::move(limb));
  }
  const int frames = data->num_frames();
  Random random(options.seed, kDropouts);
  const int length = std::min(frames, std::max(1, static_cast<int>(std::lround(options.dropout_s * data->rate))));
  for (int d = 0; d < options.limb_dropouts && !limbs.empty(); ++d) {
    const kinematics::Limb& limb = limbs[random.Index(static_cast<int>(limbs.size()))];
    const int start = random.Index(frames - length + 1);
    Json names = Json::array();
    for (int m : limb.markers) {
      names.push_back(data->names[m]);
      for (int f = start; f < start + length; ++f) data->visible[Index(*data, f, m)] = 0;
    }
    dropouts.push_back({{"limb", limb.name}, {"markers", names}, {"start", start}, {"end", start + length}});
  }
  return dropouts;
}

// 5. Outliers among the samples still visible: outlier_fraction of them moved by outlier_mm in
// a random direction.
Json AddOutliers(const SynthOptions& options, io::MarkerData* data) {
  Json outliers = Json::array();
  if (!(options.outlier_fraction > 0 && options.outlier_mm > 0)) return outliers;
  const int num_markers = data->num_markers();
  std::vector<size_t> candidates;
  for (size_t i = 0; i < data->visible.size(); ++i) {
    if (data->visible[i]) candidates.push_back(i);
  }
  const size_t count =
      std::min(candidates.size(), static_cast<size_t>(std::llround(options.outlier_fraction * candidates.size())));
  Random random(options.seed, kOutliers);
  std::vector<size_t> chosen;
  for (size_t k = 0; k < count; ++k) {  // partial Fisher-Yates
    const size_t j = k + static_cast<size_t>(random.Index(static_cast<int>(candidates.size() - k)));
    std::swap(candidates[k], candidates[j]);
    chosen.push_back(candidates[k]);
  }
  std::sort(chosen.begin(), chosen.end());
  for (size_t i : chosen) {
    Eigen::Vector3d direction;
    do {
      direction = Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal());
    } while (direction.norm() < 1e-9);
    const Eigen::Vector3d offset = options.outlier_mm * 1e-3 * direction.normalized();
    data->positions[i] += offset;
    outliers.push_back({{"frame", static_cast<int>(i / num_markers)},
                        {"marker", data->names[i % num_markers]},
                        {"offset_m", {offset.x(), offset.y(), offset.z()}}});
  }
  return outliers;
}

// Hidden samples at zero, as a capture file stores them. @returns the fraction visible.
double ZeroHidden(io::MarkerData* data) {
  size_t visible = 0;
  for (size_t i = 0; i < data->visible.size(); ++i) {
    if (data->visible[i]) {
      ++visible;
    } else {
      data->positions[i].setZero();
    }
  }
  return data->visible.empty() ? 1.0 : static_cast<double>(visible) / static_cast<double>(data->visible.size());
}

}  // namespace

void CorruptCapture(const kinematics::Model& model,
                    const SynthOptions& options,
                    SynthCapture* capture,
                    nlohmann::ordered_json* description) {
  io::MarkerData& data = capture->markers;
  const std::vector<Eigen::Vector3d> clean = data.positions;
  const double noise_rms_mm = AddNoise(options, &data);
  (*description)["noise"] = {{"sd_mm", options.noise_mm}, {"measured_rms_mm", noise_rms_mm}};
  Json swaps = SwapLabels(options, clean, &data);
  int num_gaps = 0;
  Json gaps = AddGaps(options, &data, &num_gaps);
  Json dropouts = DropLimbs(model, options, &data);
  Json outliers = AddOutliers(options, &data);
  (*description)["visible_fraction"] = ZeroHidden(&data);
  (*description)["num_gaps"] = num_gaps;
  (*description)["gaps"] = std::move(gaps);
  (*description)["dropouts"] = std::move(dropouts);
  (*description)["outliers"] = std::move(outliers);
  (*description)["swaps"] = std::move(swaps);
}

}  // namespace wavefit::core::internal
