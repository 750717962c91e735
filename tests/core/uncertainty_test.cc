#include "core/analysis/uncertainty.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/synth/synth.h"
#include "kinematics/limbs.h"
#include "tests/core/fit_test_support.h"

namespace wavefit::core {
namespace {

using testing::DefaultTerms;
using testing::ObservationsOf;
using testing::Performer;

struct Case {
  kinematics::Model model = Performer();
  SynthCapture capture;
  Observations observations;
  FitOptions options;
  FitResult fit;
};

// A clip with noise, occlusion gaps and one whole-limb dropout, fitted as `wavefit fit` does.
void MakeCase(uint32_t seed, Case* c) {
  SynthOptions synth;
  synth.duration_s = 3;
  synth.noise_mm = 1;
  synth.occlusion_rate = 0.5;
  synth.limb_dropouts = 1;
  synth.dropout_s = 0.5;
  synth.seed = seed;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(c->model, synth, &c->capture, &error)) << error;
  c->observations = ObservationsOf(c->model, c->capture.markers);
  c->options.terms = DefaultTerms();
  ASSERT_TRUE(FitTrajectory(c->model, c->observations, c->options, &c->fit, &error)) << error;
}

// Calibration is a rate over samples: on each of two clips and pooled, the truth lies within
// 2 sigma for 90-98 % of the joint samples.
TEST(ComputeUncertainty, TruthWithinTwoSigmaAtACalibratedRateAndSigmaGrowsInTheDropout) {
  int pooled_inside = 0, pooled_total = 0;
  for (uint32_t seed : {3u, 7u}) {
    Case c;
    MakeCase(seed, &c);
    Uncertainty u;
    std::string error;
    ASSERT_TRUE(ComputeUncertainty(c.model, c.observations, c.options, WindowOptions{}, c.fit, c.capture.times,
                                   UncertaintyOptions{}, &u, &error))
        << error;
    ASSERT_EQ(u.sigma.rows(), static_cast<int>(c.capture.times.size()));
    const Eigen::MatrixXd q = c.fit.trajectory->Evaluate(c.capture.times, 0);
    int inside = 0, total = 0;
    for (int k = 0; k < q.rows(); ++k) {
      for (int dof = 6; dof < q.cols(); ++dof) {
        inside += std::abs(q(k, dof) - c.capture.truth(k, dof)) <= 2 * u.sigma(k, dof) ? 1 : 0;
        ++total;
      }
    }
    const double coverage = static_cast<double>(inside) / total;
    // The dropped limb's DOFs during the dropout against the same DOFs 0.5 s or more away from it.
    const nlohmann::json description = nlohmann::json::parse(c.capture.description_json);
    ASSERT_EQ(description["dropouts"].size(), 1u);
    const auto& dropout = description["dropouts"][0];
    const int start = dropout["start"], end = dropout["end"];
    std::vector<int> dofs;
    for (const kinematics::Limb& limb : kinematics::FindLimbs(c.model)) {
      if (limb.name == dropout["limb"].get<std::string>()) dofs = limb.dofs;
    }
    ASSERT_FALSE(dofs.empty());
    double in_sum = 0, out_sum = 0;
    int in_count = 0, out_count = 0;
    const int margin = static_cast<int>(0.5 * c.observations.rate);
    for (int k = 0; k < q.rows(); ++k) {
      for (int dof : dofs) {
        if (k >= start && k < end) {
          in_sum += u.sigma(k, dof);
          ++in_count;
        } else if (k < start - margin || k >= end + margin) {
          out_sum += u.sigma(k, dof);
          ++out_count;
        }
      }
    }
    ASSERT_GT(in_count, 0);
    ASSERT_GT(out_count, 0);
    const double ratio = (in_sum / in_count) / (out_sum / out_count);
    std::printf("seed %u: truth within 2 sigma for %.1f %% of joint samples; sigma in the dropout %.1fx outside; "
                "s = %.2f mm; uncertainty %.2f s vs fit %.2f s\n",
                seed, 100 * coverage, ratio, u.residual_sigma_m[0] * 1e3, u.seconds, c.fit.total_seconds);
    pooled_inside += inside;
    pooled_total += total;
    EXPECT_GE(ratio, 3.0) << "seed " << seed;
    EXPECT_GE(coverage, 0.90) << "seed " << seed;
    EXPECT_LE(coverage, 0.98) << "seed " << seed;
    // The noise is 1 mm per coordinate; the residual estimate should see it.
    EXPECT_NEAR(u.residual_sigma_m[0], 1e-3, 0.3e-3);
  }
  const double coverage = static_cast<double>(pooled_inside) / pooled_total;
  std::printf("pooled: truth within 2 sigma for %.1f %% of joint samples\n", 100 * coverage);
  EXPECT_GE(coverage, 0.90);
  EXPECT_LE(coverage, 0.98);
}

TEST(ComputeUncertainty, ListsTheSpansAboveTheThreshold) {
  Case c;
  MakeCase(3, &c);
  UncertaintyOptions options;
  options.threshold_rad = 0.5 * M_PI / 180;
  Uncertainty u;
  std::string error;
  ASSERT_TRUE(ComputeUncertainty(
      c.model, c.observations, c.options, WindowOptions{}, c.fit, c.capture.times, options, &u, &error))
      << error;
  ASSERT_FALSE(u.above_threshold.empty());
  for (const UncertainSpan& span : u.above_threshold) {
    ASSERT_LE(span.first_sample, span.last_sample);
    for (int i = span.first_sample; i <= span.last_sample; ++i) {
      const double threshold = IsTranslationalDof(c.model, span.dof) ? options.threshold_m : options.threshold_rad;
      EXPECT_GT(u.sigma(i, span.dof), threshold);
    }
    EXPECT_DOUBLE_EQ(span.max_sigma,
                     u.sigma.col(span.dof).segment(span.first_sample, span.last_sample - span.first_sample + 1).maxCoeff());
  }
}

TEST(ComputeUncertainty, RejectsASequentialFit) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 1;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  FitOptions options;
  options.method = Method::kSequential;
  FitResult fit;
  ASSERT_TRUE(FitTrajectory(model, observations, options, &fit, &error)) << error;
  Uncertainty u;
  EXPECT_FALSE(ComputeUncertainty(
      model, observations, options, WindowOptions{}, fit, capture.times, UncertaintyOptions{}, &u, &error));
  EXPECT_NE(error.find("batch"), std::string::npos) << error;
}

TEST(IsTranslationalDof, BasePositionIsTranslationalAndRevoluteJointsAreNot) {
  const kinematics::Model model = Performer();
  for (int dof = 0; dof < 3; ++dof) EXPECT_FALSE(IsTranslationalDof(model, dof));
  for (int dof = 3; dof < 6; ++dof) EXPECT_TRUE(IsTranslationalDof(model, dof));
  EXPECT_FALSE(IsTranslationalDof(model, 6));
}

}  // namespace
}  // namespace wavefit::core
