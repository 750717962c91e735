#include "core/fit/fit_errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/synth/synth.h"
#include "tests/core/fit_test_support.h"

namespace wavefit::core {
namespace {

using testing::ObservationsOf;
using testing::Performer;

TEST(ComputeFitErrors, TheTruthLeavesExactlyTheNoise) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 1;
  synth.noise_mm = 2;
  synth.occlusion_rate = 0.5;
  synth.seed = 8;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  const FitErrors errors = ComputeFitErrors(model, observations, capture.truth);
  // 2 mm per coordinate: sqrt(3) * 2 mm per marker.
  EXPECT_NEAR(errors.marker_rms_m, std::sqrt(3.0) * 2e-3, 0.1e-3);
  EXPECT_EQ(errors.observations, static_cast<int>(observations.list.size()));
  ASSERT_EQ(errors.per_frame_rms_m.size(), static_cast<size_t>(observations.num_frames()));
  ASSERT_EQ(errors.per_marker_rms_m.size(), model.markers().size());
  double sum = 0, max = 0;
  int n = 0;
  for (int k = 0; k < observations.num_frames(); ++k) {
    const int count = observations.frame_begin[k + 1] - observations.frame_begin[k];
    sum += errors.per_frame_rms_m[k] * errors.per_frame_rms_m[k] * count;
    n += count;
    max = std::max(max, errors.per_frame_rms_m[k]);
    // Fig. 6's metric: sqrt of the frame's sum of squares over its count.
    if (count > 0) {
      EXPECT_NEAR(errors.per_frame_error_m[k], errors.per_frame_rms_m[k] / std::sqrt(count), 1e-12);
    }
  }
  EXPECT_NEAR(std::sqrt(sum / n), errors.marker_rms_m, 1e-12) << "frames add up to the whole";
  EXPECT_GE(errors.max_error_m, max);

  // Evaluating a trajectory through the samples gives the same errors.
  const SampledTrajectory trajectory(capture.times, capture.truth, model.dof_names());
  EXPECT_NEAR(
      ComputeFitErrors(model, observations, trajectory).marker_rms_m, errors.marker_rms_m, 1e-12);
}

TEST(ComputeFitErrors, AMarkerNeverSeenHasNoRms) {
  const kinematics::Model model = Performer();
  Observations observations;
  observations.times = {0, 0.1};
  observations.rate = 10;
  observations.num_model_markers = model.num_markers();
  observations.list = {{0, 0, Eigen::Vector3d(0, 0, 1)}, {1, 0, Eigen::Vector3d(0, 0, 1)}};
  observations.frame_begin = {0, 1, 2};
  const FitErrors errors =
      ComputeFitErrors(model, observations, Eigen::MatrixXd::Zero(2, model.num_dofs()));
  EXPECT_FALSE(std::isnan(errors.per_marker_rms_m[0]));
  EXPECT_TRUE(std::isnan(errors.per_marker_rms_m[1]));
}

TEST(EstimateMarkerNoise, RecoversTheNoiseOfSmoothPaths) {
  const kinematics::Model model = Performer();
  for (double noise_mm : {0.5, 2.0}) {
    SynthOptions synth;
    synth.duration_s = 2;
    synth.noise_mm = noise_mm;
    synth.seed = 9;
    SynthCapture capture;
    std::string error;
    ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
    const Observations observations = ObservationsOf(model, capture.markers);
    EXPECT_NEAR(EstimateMarkerNoise(observations), noise_mm * 1e-3, 0.15 * noise_mm * 1e-3)
        << noise_mm;
    EXPECT_NEAR(DefaultToleranceM(observations),
                1.25 * std::sqrt(3.0) * EstimateMarkerNoise(observations),
                1e-15);
  }
}

}  // namespace
}  // namespace wavefit::core
