#include "core/analysis/self_check.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "core/fit/fit.h"
#include "core/fit/frame_ik.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/limbs.h"

namespace wavefit::core {

namespace {

using Clock = std::chrono::steady_clock;

double Uniform(std::mt19937* random, double lo, double hi) {
  return lo + (hi - lo) * ((*random)() / 4294967296.0);
}

// visible[k][j]: marker j seen at frame k.
std::vector<std::vector<bool>> Visibility(const Observations& observations) {
  std::vector<std::vector<bool>> visible(observations.num_frames(),
                                         std::vector<bool>(observations.num_model_markers, false));
  for (const Observation& o : observations.list) visible[o.frame][o.marker] = true;
  return visible;
}

bool Overlaps(const HiddenSpan& a, int marker, int first, int last) {
  if (first > a.last_frame || last < a.first_frame) return false;
  return std::find(a.markers.begin(), a.markers.end(), marker) != a.markers.end();
}

// The hidden measurements' fill errors for poses q (frames x DOFs), into the spans.
void FillErrors(const kinematics::Model& model,
                const Observations& observations,
                const Eigen::MatrixXd& q,
                std::vector<HiddenSpan>* spans,
                bool batch) {
  kinematics::ModelData data(model);
  std::vector<double> sum(spans->size(), 0), worst(spans->size(), 0);
  std::vector<int> count(spans->size(), 0);
  for (size_t s = 0; s < spans->size(); ++s) {
    const HiddenSpan& span = (*spans)[s];
    for (int k = span.first_frame; k <= span.last_frame; ++k) {
      kinematics::ForwardKinematics(model, q.row(k).transpose(), &data);
      for (int i = observations.frame_begin[k]; i < observations.frame_begin[k + 1]; ++i) {
        const Observation& o = observations.list[i];
        if (std::find(span.markers.begin(), span.markers.end(), o.marker) == span.markers.end()) continue;
        const double e = (data.p_WM[o.marker] - o.y_W).norm();
        sum[s] += e * e;
        worst[s] = std::max(worst[s], e);
        ++count[s];
      }
    }
  }
  for (size_t s = 0; s < spans->size(); ++s) {
    HiddenSpan& span = (*spans)[s];
    span.samples = count[s];
    const double rms = count[s] > 0 ? std::sqrt(sum[s] / count[s]) : 0;
    (batch ? span.fit_rms_m : span.ik_rms_m) = rms;
    (batch ? span.fit_max_m : span.ik_max_m) = worst[s];
  }
}

}  // namespace

bool SelfCheckOptions::IsValid(std::string* error) const {
  if (marker_spans < 0 || marker_spans > 1000) {
    *error = "marker_spans must be 0..1000, got " + std::to_string(marker_spans);
    return false;
  }
  if (!(min_span_s > 0) || !(max_span_s >= min_span_s) || !std::isfinite(max_span_s)) {
    *error = "min_span_s and max_span_s must satisfy 0 < min_span_s <= max_span_s";
    return false;
  }
  if (limb_span && !(limb_span_s > 0 && std::isfinite(limb_span_s))) {
    *error = "limb_span_s must be > 0";
    return false;
  }
  if (marker_spans == 0 && !limb_span) {
    *error = "nothing to hide: marker_spans is 0 and limb_span is off";
    return false;
  }
  return true;
}

std::vector<HiddenSpan> ChooseHiddenSpans(const kinematics::Model& model,
                                          const Observations& observations,
                                          const SelfCheckOptions& options) {
  std::mt19937 random(options.seed);
  const int frames = observations.num_frames();
  const double rate = observations.rate;
  const auto visible = Visibility(observations);
  std::vector<HiddenSpan> spans;
  auto visible_fraction = [&](const std::vector<int>& markers, int first, int last) {
    int seen = 0;
    for (int k = first; k <= last; ++k) {
      for (int j : markers) seen += visible[k][j] ? 1 : 0;
    }
    return static_cast<double>(seen) / ((last - first + 1) * markers.size());
  };
  if (options.limb_span) {
    std::vector<kinematics::Limb> limbs;
    for (kinematics::Limb& limb : kinematics::FindLimbs(model)) {
      if (!limb.markers.empty()) limbs.push_back(std::move(limb));
    }
    const int length = std::max(1, static_cast<int>(std::lround(options.limb_span_s * rate)));
    for (int attempt = 0; attempt < 100 && !limbs.empty() && length < frames; ++attempt) {
      const kinematics::Limb& limb = limbs[random() % limbs.size()];
      const int first = static_cast<int>(random() % (frames - length + 1));
      const int last = first + length - 1;
      if (visible_fraction(limb.markers, first, last) < 0.8) continue;
      HiddenSpan span;
      span.kind = "limb";
      span.name = limb.name;
      span.markers = limb.markers;
      span.first_frame = first;
      span.last_frame = last;
      span.seconds = length / rate;
      spans.push_back(std::move(span));
      break;
    }
  }
  const int markers = observations.num_model_markers;
  for (int added = 0, attempt = 0; added < options.marker_spans && attempt < 200 * options.marker_spans && markers > 0;
       ++attempt) {
    const int marker = static_cast<int>(random() % markers);
    const int length =
        std::max(1, static_cast<int>(std::lround(Uniform(&random, options.min_span_s, options.max_span_s) * rate)));
    if (length >= frames) continue;
    const int first = static_cast<int>(random() % (frames - length + 1));
    const int last = first + length - 1;
    if (visible_fraction({marker}, first, last) < 0.8) continue;
    if (std::any_of(spans.begin(), spans.end(), [&](const HiddenSpan& s) { return Overlaps(s, marker, first, last); }))
      continue;
    HiddenSpan span;
    span.kind = "marker";
    span.name = model.markers()[marker].name;
    span.markers = {marker};
    span.first_frame = first;
    span.last_frame = last;
    span.seconds = length / rate;
    spans.push_back(std::move(span));
    ++added;
  }
  return spans;
}

Observations HideSpans(const Observations& observations, const std::vector<HiddenSpan>& spans) {
  Observations kept;
  kept.times = observations.times;
  kept.rate = observations.rate;
  kept.num_model_markers = observations.num_model_markers;
  kept.frame_begin.assign(1, 0);
  for (int k = 0; k < observations.num_frames(); ++k) {
    for (int i = observations.frame_begin[k]; i < observations.frame_begin[k + 1]; ++i) {
      const Observation& o = observations.list[i];
      const bool hidden = std::any_of(
          spans.begin(), spans.end(), [&](const HiddenSpan& s) { return Overlaps(s, o.marker, k, k); });
      if (!hidden) kept.list.push_back(o);
    }
    kept.frame_begin.push_back(static_cast<int>(kept.list.size()));
  }
  return kept;
}

bool RunSelfCheck(const kinematics::Model& model,
                  const Observations& observations,
                  const FitOptions& options,
                  const WindowOptions& window_options,
                  const SelfCheckOptions& check_options,
                  SelfCheckResult* result,
                  std::string* error) {
  const auto start = Clock::now();
  *result = SelfCheckResult();
  if (!check_options.IsValid(error)) return false;
  std::vector<HiddenSpan> spans = ChooseHiddenSpans(model, observations, check_options);
  if (spans.empty()) {
    *error = "self-check: no span of visible data to hide (clip too short or too sparse)";
    return false;
  }
  const Observations kept = HideSpans(observations, spans);
  FitOptions refit_options = options;
  refit_options.on_round = nullptr;
  WindowOptions refit_windows = window_options;
  refit_windows.on_window = nullptr;
  FitResult refit;
  std::vector<WindowSummary> windows;
  if (!FitTrajectoryWindowed(model, kept, refit_options, refit_windows, &refit, &windows, error)) {
    *error = "self-check refit: " + *error;
    return false;
  }
  FillErrors(model, observations, refit.trajectory->Evaluate(observations.times, 0), &spans, true);
  FrameIkResult ik;
  if (!SolveFrameIk(model, kept, options.frame_ik, &ik, error, options.base_rotation_reference)) {
    *error = "self-check per-frame IK: " + *error;
    return false;
  }
  FillErrors(model, observations, ik.poses, &spans, false);
  double fit_sum = 0, ik_sum = 0;
  for (const HiddenSpan& span : spans) {
    result->samples += span.samples;
    fit_sum += span.fit_rms_m * span.fit_rms_m * span.samples;
    ik_sum += span.ik_rms_m * span.ik_rms_m * span.samples;
  }
  if (result->samples > 0) {
    result->fit_rms_m = std::sqrt(fit_sum / result->samples);
    result->ik_rms_m = std::sqrt(ik_sum / result->samples);
  }
  result->spans = std::move(spans);
  result->seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return true;
}

}  // namespace wavefit::core
