// The reweighted robust loss of the batch fit (core/fit/internal/robust_weights.h), end to end on
// synthetic clips with known corruption, against the plain least squares of the same fit.

#include "core/fit/internal/robust_weights.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/fit/fit.h"
#include "core/fit/fit_errors.h"
#include "core/synth/synth.h"
#include "tests/core/fit_test_support.h"

namespace wavefit::core {
namespace {

using testing::ObservationsOf;
using testing::Performer;

double JointRmsDeg(const FitResult& result, const SynthCapture& capture) {
  return testing::JointRmsDeg(*result.trajectory, capture);
}

// Joint RMS of the default (robust) fit and of the same fit without the loss.
std::pair<double, double> RobustAndPlain(const SynthOptions& synth) {
  const kinematics::Model model = Performer();
  SynthCapture capture;
  std::string error;
  EXPECT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  FitOptions robust;
  FitOptions plain;
  plain.marker_loss.type = LossType::kNone;
  FitResult a, b;
  EXPECT_TRUE(FitTrajectory(model, observations, robust, &a, &error)) << error;
  EXPECT_TRUE(FitTrajectory(model, observations, plain, &b, &error)) << error;
  return {JointRmsDeg(a, capture), JointRmsDeg(b, capture)};
}

SynthOptions Clip() {
  SynthOptions synth;
  synth.duration_s = 5;
  synth.rate_hz = 60;
  synth.noise_mm = 1;
  synth.occlusion_rate = 0.5;  // about 10 % of samples missing
  synth.seed = 21;
  return synth;
}

TEST(RobustWeights, CauchyAndHuberDiscountLargeResidualsOnly) {
  const kinematics::Model model = Performer();
  SynthOptions synth = Clip();
  synth.duration_s = 1;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  Observations observations = ObservationsOf(model, capture.markers);
  observations.list[10].y_W += Eigen::Vector3d(0.1, 0, 0);  // one 10 cm outlier
  for (LossType type : {LossType::kCauchy, LossType::kHuber}) {
    RobustLossOptions loss{type};
    const std::vector<double> w =
        internal::RobustWeights(model, observations, internal::ResidualNorms(model, observations, capture.truth),
                                loss, EstimateMarkerNoise(observations));
    ASSERT_EQ(w.size(), observations.list.size());
    int low = 0;
    for (size_t i = 0; i < w.size(); ++i) {
      EXPECT_GT(w[i], 0.0);
      EXPECT_LE(w[i], 1.0);
      if (i != 10 && w[i] < 0.5) ++low;
    }
    EXPECT_LT(w[10], 0.1) << LossTypeName(type);
    EXPECT_LT(low, static_cast<int>(w.size()) / 100) << "clean samples discounted";
  }
  const std::vector<double> none =
      internal::RobustWeights(model, observations, internal::ResidualNorms(model, observations, capture.truth),
                              RobustLossOptions{}, 1e-3);
  for (double v : none) EXPECT_EQ(v, 1.0);
}

TEST(RobustWeights, OutliersAndSwapsCostTheDefaultFitLittle) {
  SynthOptions outliers = Clip();
  outliers.outlier_fraction = 0.01;
  outliers.outlier_mm = 150;
  SynthOptions swaps = Clip();
  swaps.label_swaps = 6;
  swaps.swap_s = 0.5;
  const auto [outliers_robust, outliers_plain] = RobustAndPlain(outliers);
  const auto [swaps_robust, swaps_plain] = RobustAndPlain(swaps);
  const auto [clean_robust, clean_plain] = RobustAndPlain(Clip());
  std::printf("joint RMS deg, robust (default) vs plain: 1%% outliers of 15 cm %.3f vs %.3f; "
              "6 swaps of 0.5 s %.3f vs %.3f; clean %.3f vs %.3f\n",
              outliers_robust, outliers_plain, swaps_robust, swaps_plain, clean_robust, clean_plain);
  EXPECT_LT(outliers_robust, 0.6);
  EXPECT_LT(swaps_robust, 0.6);
  // On clean data the loss discounts a few samples of the fast movements that the plain fit
  // uses: it costs under 10 % against the plain fit of the same basis, and it must not be worse
  // than a plain fit from the coarse start of level 3 (11 B-splines).
  EXPECT_LT(clean_robust, 1.10 * clean_plain);
  {
    const kinematics::Model model = Performer();
    SynthCapture capture;
    std::string error;
    ASSERT_TRUE(SynthesizeCapture(model, Clip(), &capture, &error)) << error;
    FitOptions before;
    before.marker_loss.type = LossType::kNone;
    before.basis.coarse_level = 3;
    FitResult fit;
    ASSERT_TRUE(FitTrajectory(model, ObservationsOf(model, capture.markers), before, &fit, &error)) << error;
    const double clean_before = JointRmsDeg(fit, capture);
    std::printf("clean, the plain fit from level 3: %.3f\n", clean_before);
    EXPECT_LT(clean_robust, 1.05 * clean_before);
  }
  // The corruption does hurt the plain fit: otherwise this test shows nothing.
  EXPECT_GT(outliers_plain, 1.2 * outliers_robust);
  EXPECT_GT(swaps_plain, 2 * swaps_robust);
}

}  // namespace
}  // namespace wavefit::core
