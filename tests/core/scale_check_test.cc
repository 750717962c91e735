#include "core/setup/scale_check.h"

#include <gtest/gtest.h>

#include "core/synth/synth.h"
#include "kinematics/scaling.h"
#include "tests/core/fit_test_support.h"

namespace wavefit::core {
namespace {

using testing::ObservationsOf;
using testing::Performer;

TEST(CompareMarkerDistances, FindsTheSegmentsOfAModelScaledAwayFromTheCapture) {
  const kinematics::Model truth = Performer();
  SynthOptions synth;
  synth.duration_s = 1;
  synth.noise_mm = 1;
  synth.occlusion_rate = 0.5;
  synth.seed = 12;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(truth, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(truth, capture.markers);

  // The capture's own model: every compared segment within noise of 1, no warning.
  const std::vector<SegmentScale> same = CompareMarkerDistances(truth, observations);
  ASSERT_GE(same.size(), 5u) << "the CMU set has several bodies with two or more markers";
  for (const SegmentScale& segment : same) EXPECT_NEAR(segment.ratio, 1, 0.02) << segment.body;
  EXPECT_TRUE(BadlyScaledSegments(same).empty());
  EXPECT_FALSE(IsBadlyScaled(same));

  // The thighs shrunk to 1/1.3: the capture's thigh markers are 1.3 times as far apart.
  kinematics::Model small = truth;
  ASSERT_TRUE(
      kinematics::ApplyScales(1.0, {{"l_femur", 1 / 1.3}, {"r_femur", 1 / 1.3}}, &small, &error))
      << error;
  const std::vector<SegmentScale> legs = CompareMarkerDistances(small, observations);
  EXPECT_TRUE(IsBadlyScaled(legs)) << "30 % on the legs";
  const std::vector<SegmentScale> bad = BadlyScaledSegments(legs);
  ASSERT_FALSE(bad.empty());
  for (const SegmentScale& segment : bad) {
    EXPECT_NEAR(segment.ratio, 1.3, 0.03) << segment.body;
    EXPECT_TRUE(segment.body.find("femur") != std::string::npos ||
                segment.body.find("tibia") != std::string::npos ||
                segment.body.find("foot") != std::string::npos)
        << segment.body << ": only the scaled subtrees";
  }
  // A uniform 12 % is typical of every segment; 12 % on one segment alone is a marker placement.
  kinematics::Model uniform = truth;
  ASSERT_TRUE(kinematics::ApplyScales(1 / 1.12, {}, &uniform, &error)) << error;
  EXPECT_TRUE(IsBadlyScaled(CompareMarkerDistances(uniform, observations)));
  std::vector<SegmentScale> one_off = same;
  one_off[0].ratio = 1.12;
  EXPECT_FALSE(IsBadlyScaled(one_off));
  one_off[0].ratio = 1.3;
  EXPECT_TRUE(IsBadlyScaled(one_off));
}

}  // namespace
}  // namespace wavefit::core
