#include "core/analysis/self_check.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "core/synth/synth.h"
#include "tests/core/fit_test_support.h"

namespace wavefit::core {
namespace {

using testing::DefaultTerms;
using testing::ObservationsOf;
using testing::Performer;

Observations Clip(const kinematics::Model& model, double duration, uint32_t seed) {
  SynthOptions synth;
  synth.duration_s = duration;
  synth.noise_mm = 1;
  synth.occlusion_rate = 0.3;
  synth.seed = seed;
  SynthCapture capture;
  std::string error;
  EXPECT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  return ObservationsOf(model, capture.markers);
}

TEST(ChooseHiddenSpans, SeededSpansOfTheAskedLengthsAndOneWholeLimb) {
  const kinematics::Model model = Performer();
  const Observations observations = Clip(model, 4, 5);
  SelfCheckOptions options;
  options.marker_spans = 6;
  const std::vector<HiddenSpan> spans = ChooseHiddenSpans(model, observations, options);
  ASSERT_EQ(spans.size(), 7u);
  int limbs = 0;
  for (size_t i = 0; i < spans.size(); ++i) {
    const HiddenSpan& span = spans[i];
    EXPECT_GE(span.first_frame, 0);
    EXPECT_LT(span.last_frame, observations.num_frames());
    EXPECT_NEAR(span.seconds, (span.last_frame - span.first_frame + 1) / observations.rate, 1e-9);
    if (span.kind == "limb") {
      ++limbs;
      EXPECT_GT(span.markers.size(), 1u);
      EXPECT_NEAR(span.seconds, options.limb_span_s, 0.5 / observations.rate);
    } else {
      ASSERT_EQ(span.markers.size(), 1u);
      EXPECT_GE(span.seconds, options.min_span_s - 1 / observations.rate);
      EXPECT_LE(span.seconds, options.max_span_s + 1 / observations.rate);
    }
    for (size_t j = 0; j < i; ++j) {
      const bool same_marker = std::find(spans[j].markers.begin(), spans[j].markers.end(), span.markers[0]) !=
                               spans[j].markers.end();
      const bool overlap = span.first_frame <= spans[j].last_frame && spans[j].first_frame <= span.last_frame;
      EXPECT_FALSE(same_marker && overlap) << "spans " << j << " and " << i;
    }
  }
  EXPECT_EQ(limbs, 1);
  // Reproducible with the seed, different with another.
  const std::vector<HiddenSpan> again = ChooseHiddenSpans(model, observations, options);
  ASSERT_EQ(again.size(), spans.size());
  for (size_t i = 0; i < spans.size(); ++i) {
    EXPECT_EQ(again[i].markers, spans[i].markers);
    EXPECT_EQ(again[i].first_frame, spans[i].first_frame);
  }
  options.seed = 2;
  const std::vector<HiddenSpan> other = ChooseHiddenSpans(model, observations, options);
  bool differs = other.size() != spans.size();
  for (size_t i = 0; !differs && i < spans.size(); ++i) differs = other[i].first_frame != spans[i].first_frame;
  EXPECT_TRUE(differs);
}

TEST(HideSpans, RemovesExactlyTheSpansObservations) {
  const kinematics::Model model = Performer();
  const Observations observations = Clip(model, 3, 6);
  SelfCheckOptions options;
  const std::vector<HiddenSpan> spans = ChooseHiddenSpans(model, observations, options);
  const Observations kept = HideSpans(observations, spans);
  ASSERT_EQ(kept.num_frames(), observations.num_frames());
  ASSERT_EQ(kept.frame_begin.size(), observations.frame_begin.size());
  int hidden = 0;
  for (const Observation& o : observations.list) {
    for (const HiddenSpan& span : spans) {
      if (o.frame >= span.first_frame && o.frame <= span.last_frame &&
          std::find(span.markers.begin(), span.markers.end(), o.marker) != span.markers.end()) {
        ++hidden;
        break;
      }
    }
  }
  EXPECT_GT(hidden, 0);
  EXPECT_EQ(kept.list.size() + hidden, observations.list.size());
  for (const Observation& o : kept.list) {
    for (const HiddenSpan& span : spans) {
      const bool in_span = o.frame >= span.first_frame && o.frame <= span.last_frame &&
                           std::find(span.markers.begin(), span.markers.end(), o.marker) != span.markers.end();
      EXPECT_FALSE(in_span);
    }
  }
  for (int k = 0; k < kept.num_frames(); ++k) {
    for (int i = kept.frame_begin[k]; i < kept.frame_begin[k + 1]; ++i) EXPECT_EQ(kept.list[i].frame, k);
  }
}

TEST(RunSelfCheck, TheBatchFitFillsHiddenSpansBetterThanPerFrameIk) {
  const kinematics::Model model = Performer();
  const Observations observations = Clip(model, 3, 9);
  FitOptions options;
  options.terms = DefaultTerms();
  SelfCheckOptions check;
  check.marker_spans = 4;
  SelfCheckResult result;
  std::string error;
  ASSERT_TRUE(RunSelfCheck(model, observations, options, WindowOptions{}, check, &result, &error)) << error;
  ASSERT_EQ(result.spans.size(), 5u);
  int samples = 0;
  for (const HiddenSpan& span : result.spans) {
    EXPECT_GT(span.samples, 0);
    EXPECT_GE(span.fit_max_m, span.fit_rms_m);
    EXPECT_GE(span.ik_max_m, span.ik_rms_m);
    samples += span.samples;
  }
  EXPECT_EQ(result.samples, samples);
  std::printf("fill error: wavelet %.2f mm, per-frame IK %.2f mm over %d samples\n", result.fit_rms_m * 1e3,
              result.ik_rms_m * 1e3, result.samples);
  EXPECT_GT(result.fit_rms_m, 0);
  EXPECT_LT(result.fit_rms_m, result.ik_rms_m);
}

TEST(SelfCheckOptions, RejectsNothingToHideAndBadLengths) {
  SelfCheckOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.marker_spans = 0;
  options.limb_span = false;
  EXPECT_FALSE(options.IsValid(&error));
  options = SelfCheckOptions();
  options.max_span_s = 0.1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_span_s"), std::string::npos) << error;
}

}  // namespace
}  // namespace wavefit::core
