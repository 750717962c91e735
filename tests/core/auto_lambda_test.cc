#include "core/analysis/auto_lambda.h"

#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/analysis/linearized_fit.h"
#include "core/synth/synth.h"
#include "tests/core/fit_test_support.h"

namespace wavefit::core {
namespace {

using testing::DefaultTerms;
using testing::ObservationsOf;
using testing::Performer;

using testing::JointRmsDeg;

SynthCapture Capture(const kinematics::Model& model, double noise_mm, uint32_t seed) {
  SynthOptions synth;
  synth.duration_s = 2;
  synth.noise_mm = noise_mm;
  synth.occlusion_rate = 0.5;
  synth.seed = seed;
  SynthCapture capture;
  std::string error;
  EXPECT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  return capture;
}

FitOptions DefaultOptions() {
  FitOptions options;
  options.terms = DefaultTerms();
  return options;
}

// A synthetic clip (2 s, gaps) and its fit with `options`: where the tests of the selection start.
struct FittedClip {
  kinematics::Model model = Performer();
  SynthCapture capture;
  Observations observations;
  FitResult fit;
  const BasisTrajectory& trajectory() const { return dynamic_cast<const BasisTrajectory&>(*fit.trajectory); }
};

bool FitClip(double noise_mm, uint32_t seed, const FitOptions& options, FittedClip* clip) {
  clip->capture = Capture(clip->model, noise_mm, seed);
  clip->observations = ObservationsOf(clip->model, clip->capture.markers);
  std::string error;
  const bool ok = FitTrajectory(clip->model, clip->observations, options, &clip->fit, &error);
  EXPECT_TRUE(ok) << error;
  return ok;
}

TEST(SelectLambda, CriterionHasAnInteriorMinimumAndTheTraceFallsWithLambda) {
  const FitOptions options = DefaultOptions();
  FittedClip clip;
  ASSERT_TRUE(FitClip(1.0, 11, options, &clip));
  const kinematics::Model& model = clip.model;
  const Observations& observations = clip.observations;
  const FitResult& fit = clip.fit;
  const BasisTrajectory& trajectory = clip.trajectory();
  std::string error;
  AutoLambdaOptions gcv;
  gcv.criterion = LambdaCriterion::kGcv;
  gcv.min_lambda = 1e-15;
  gcv.max_lambda = 1e-6;
  gcv.points_per_decade = 1;
  gcv.full_grid = true;
  LambdaSelection selection;
  ASSERT_TRUE(SelectLambda(model, observations, options, trajectory, fit.term_parameters, gcv, &selection, &error))
      << error;
  ASSERT_GE(selection.lambdas.size(), 10u);
  const size_t best = std::min_element(selection.criterion.begin(), selection.criterion.end()) -
                      selection.criterion.begin();
  EXPECT_EQ(selection.lambda, selection.lambdas[best]);
  EXPECT_GT(best, 0u) << "the grid's smallest lambda is the minimum";
  EXPECT_LT(best, selection.lambdas.size() - 1) << "the grid's largest lambda is the minimum";
  for (size_t i = 1; i < selection.lambdas.size(); ++i) {
    EXPECT_LT(selection.effective_parameters[i], selection.effective_parameters[i - 1]) << "at " << i;
    EXPECT_GE(selection.rss_m2[i], 0.999 * selection.rss_m2[i - 1]) << "more smoothing fitted better at " << i;
  }
  EXPECT_GT(selection.effective_parameters.back(), 0);

  // The held-out span criterion on the same fit, searched above the default weight too: finite,
  // its minimum chosen and inside the points tried (the walk stops where it rises).
  LambdaSelection held_out;
  AutoLambdaOptions wide;
  wide.criterion = LambdaCriterion::kHeldOutSpans;
  wide.min_lambda = 1e-13;
  wide.max_lambda = 1e-9;
  ASSERT_TRUE(SelectLambda(model, observations, options, trajectory, fit.term_parameters, wide, &held_out, &error))
      << error;
  ASSERT_GE(held_out.lambdas.size(), 4u);
  const size_t held_out_best = std::min_element(held_out.criterion.begin(), held_out.criterion.end()) -
                               held_out.criterion.begin();
  EXPECT_EQ(held_out.lambda, held_out.lambdas[held_out_best]);
  EXPECT_GT(held_out_best, 0u);
  EXPECT_LT(held_out_best, held_out.lambdas.size() - 1);
  for (double value : held_out.criterion) EXPECT_TRUE(std::isfinite(value) && value > 0);

  // Held-out single samples: a criterion at every point tried, the walk's minimum chosen.
  AutoLambdaOptions samples = wide;
  ASSERT_TRUE(ParseLambdaCriterion("held_out_samples", &samples.criterion));
  LambdaSelection by_samples;
  ASSERT_TRUE(
      SelectLambda(model, observations, options, trajectory, fit.term_parameters, samples, &by_samples, &error))
      << error;
  EXPECT_EQ(by_samples.method, LambdaCriterion::kHeldOutSamples);
  for (double value : by_samples.criterion) EXPECT_TRUE(std::isfinite(value) && value > 0);
  EXPECT_EQ(by_samples.lambda, by_samples.lambdas[std::min_element(by_samples.criterion.begin(),
                                                                   by_samples.criterion.end()) -
                                                  by_samples.criterion.begin()]);
}

// The prediction's cost is evaluated on the linearisation's problem: at the fit's own
// coefficients and weight it is Ceres' final cost of the fit. (With the robust loss applied as
// fixed weights, the default, the fit's last solve used the weights from before it and the
// linearisation those at its solution: the two costs differ slightly.)
TEST(LinearizedFit, CostAtTheFitIsTheFitsFinalCost) {
  FitOptions options = DefaultOptions();
  options.marker_loss.reweight = false;
  FittedClip clip;
  ASSERT_TRUE(FitClip(1.0, 5, options, &clip));
  const FitResult& fit = clip.fit;
  LinearizedFit linearized;
  std::string error;
  ASSERT_TRUE(LinearizeFit(clip.model, clip.observations, options, clip.trajectory(), fit.term_parameters,
                           &linearized, &error))
      << error;
  EXPECT_NEAR(linearized.Cost(linearized.c, options.prior.lambda), fit.final_cost, 1e-9 * fit.final_cost);
  // Doubling the weight adds the prior's cost once more: positive, and the data part unchanged.
  const double prior = linearized.Cost(linearized.c, 2 * options.prior.lambda) - fit.final_cost;
  EXPECT_GT(prior, 0);
  EXPECT_NEAR(linearized.Cost(linearized.c, 0), fit.final_cost - prior, 1e-9 * fit.final_cost);
}

// The Gauss-Newton step from the fit at its own weight, RMS over the frames and joints, degrees.
double StepAtOwnLambdaDeg(const LinearizedFit& fit, const FitOptions& options, const Observations& observations,
                          const kinematics::Model& model) {
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(fit.Hessian(options.prior.lambda));
  EXPECT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::VectorXd step = ldlt.solve(fit.Gradient(options.prior.lambda));
  const Eigen::MatrixXd dq = fit.TrajectoryOf(step, model.dof_names()).Evaluate(observations.times, 0);
  const Eigen::MatrixXd joints = dq.rightCols(dq.cols() - 6);
  return std::sqrt(joints.squaredNorm() / joints.size()) * 180 / M_PI;
}

// With the robust loss applied by reweighting (the default), the linearisation with the fit's
// weights is the problem the fit solved, so the fit is nearly its minimum; the loss on the raw
// residuals is another problem, whose minimum lies elsewhere (0.74 degrees away on this clip).
TEST(LinearizedFit, FitWeightsMakeTheFitNearlyItsOwnMinimum) {
  const FitOptions options = DefaultOptions();
  FittedClip clip;
  ASSERT_TRUE(FitClip(0.5, 10, options, &clip));
  const kinematics::Model& model = clip.model;
  const Observations& observations = clip.observations;
  const FitResult& fit = clip.fit;
  const BasisTrajectory& trajectory = clip.trajectory();
  std::string error;
  LinearizedFit weighted, raw;
  ASSERT_TRUE(LinearizeFit(model, observations, options, trajectory, fit.term_parameters, &weighted, &error, nullptr,
                           DataWeights::kFit))
      << error;
  ASSERT_TRUE(
      LinearizeFit(model, observations, options, trajectory, fit.term_parameters, &raw, &error, nullptr,
                   DataWeights::kRawLoss))
      << error;
  ASSERT_EQ(weighted.weights.size(), observations.list.size());
  EXPECT_TRUE(raw.weights.empty());
  for (double w : weighted.weights) ASSERT_TRUE(w > 0 && w <= 1) << w;
  const double own = StepAtOwnLambdaDeg(weighted, options, observations, model);
  const double other = StepAtOwnLambdaDeg(raw, options, observations, model);
  std::printf("step at the fit's own lambda: %.3f deg with its weights, %.3f with the loss\n", own, other);
  EXPECT_LT(own, 0.25);
  EXPECT_LT(own, 0.5 * other);
}

// A clip whose markers leave joints ambiguous (seed 10, 1 mm): plain GCV walks to a weight
// whose step moves the joints several degrees per millimetre at the markers, and its joint
// error doubles against the fixed default; the step bound keeps a weight near the default's.
TEST(SelectLambda, StepBoundKeepsAWeightTheMarkersCannotJudge) {
  const FitOptions options = DefaultOptions();
  FittedClip clip;
  ASSERT_TRUE(FitClip(1.0, 10, options, &clip));
  const kinematics::Model& model = clip.model;
  const Observations& observations = clip.observations;
  const SynthCapture& capture = clip.capture;
  const FitResult& fit = clip.fit;
  std::string error;
  const double at_default = JointRmsDeg(*fit.trajectory, capture);
  AutoLambdaOptions plain;
  plain.max_joint_per_marker = 0;
  FitResult unbounded = fit, bounded = fit;
  AutoLambdaResult plain_selection, bounded_selection;
  ASSERT_TRUE(ApplyAutoLambda(model, observations, options, WindowOptions{}, plain, &unbounded, &plain_selection,
                              &error))
      << error;
  ASSERT_TRUE(ApplyAutoLambda(model, observations, options, WindowOptions{}, AutoLambdaOptions{}, &bounded,
                              &bounded_selection, &error))
      << error;
  const double unbounded_rms = JointRmsDeg(*unbounded.trajectory, capture);
  const double bounded_rms = JointRmsDeg(*bounded.trajectory, capture);
  std::printf("default %.3f deg; plain GCV lambda %.3g: %.3f deg; bounded lambda %.3g: %.3f deg\n", at_default,
              plain_selection.windows[0].lambda, unbounded_rms, bounded_selection.windows[0].lambda, bounded_rms);
  EXPECT_GT(unbounded_rms, 1.5 * at_default);
  EXPECT_LE(bounded_rms, 1.1 * at_default);
  // The choice is admissible, its step within the bound, and some weight tried was not.
  const LambdaSelection& w = bounded_selection.windows[0];
  ASSERT_EQ(w.admissible.size(), w.lambdas.size());
  const size_t chosen = std::find(w.lambdas.begin(), w.lambdas.end(), w.lambda) - w.lambdas.begin();
  ASSERT_LT(chosen, w.lambdas.size());
  EXPECT_TRUE(w.admissible[chosen]);
  EXPECT_NE(std::find(w.admissible.begin(), w.admissible.end(), false), w.admissible.end());
  for (size_t i = 0; i < w.lambdas.size(); ++i) {
    if (w.lambdas[i] == options.prior.lambda) continue;
    EXPECT_EQ(w.admissible[i], w.joint_change_rad[i] <= AutoLambdaOptions{}.max_joint_per_marker * w.marker_change_m[i])
        << "at " << w.lambdas[i];
  }
}

TEST(SelectLambda, RejectsAnInvalidGrid) {
  AutoLambdaOptions options;
  options.max_lambda = options.min_lambda;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_lambda"), std::string::npos) << error;
}

// At 0.5, 1 and 2 mm of noise with occlusion gaps, against a half-decade grid of fixed weights
// judged with the truth: the automatic weight (GCV, the default) is within 10 % of the grid's
// best at every level and better than the default at two of the three, on a clip whose
// default weight over-smooths (error 2.2x the best at 0.5 mm). It does not on every seed:
// tools/bench/bench_trust.cc measures six. The cost (selection and re-solve against the
// default fit) is printed, not asserted: timings belong to the benchmarks.
TEST(ApplyAutoLambda, NearTheBestFixedLambdaAtThreeNoiseLevels) {
  const kinematics::Model model = Performer();
  const std::vector<double> grid = {3.16e-13, 1e-12, 3.16e-12, 1e-11, 3.16e-11, 1e-10};
  int better_than_default = 0, near_best = 0;
  for (double noise : {0.5, 1.0, 2.0}) {
    const SynthCapture capture = Capture(model, noise, 3);
    const Observations observations = ObservationsOf(model, capture.markers);
    const FitOptions options = DefaultOptions();
    double best = INFINITY, at_default = INFINITY;
    FitResult default_fit;
    std::string error;
    for (double lambda : grid) {
      FitOptions fixed = options;
      fixed.prior.lambda = lambda;
      FitResult fit;
      ASSERT_TRUE(FitTrajectory(model, observations, fixed, &fit, &error)) << error;
      const double rms = JointRmsDeg(*fit.trajectory, capture);
      std::printf("  fixed lambda %.3g: joint RMS %.3f deg, %.2f s\n", lambda, rms, fit.total_seconds);
      best = std::min(best, rms);
      if (lambda == options.prior.lambda) {
        at_default = rms;
        default_fit = fit;
      }
    }
    FitResult automatic = default_fit;
    AutoLambdaResult selection;
    ASSERT_TRUE(ApplyAutoLambda(
        model, observations, options, WindowOptions{}, AutoLambdaOptions{}, &automatic, &selection, &error))
        << error;
    ASSERT_EQ(selection.windows.size(), 1u);
    const double rms = JointRmsDeg(*automatic.trajectory, capture);
    for (size_t i = 0; i < selection.windows[0].lambdas.size(); ++i) {
      std::printf("  lambda %.3g: criterion %.6g\n", selection.windows[0].lambdas[i], selection.windows[0].criterion[i]);
    }
    std::printf("noise %.1f mm: auto lambda %.3g joint RMS %.3f deg, default %.3f, best fixed %.3f; "
                "selection %.2f s vs default fit %.2f s (auto fit %.2fx a fixed fit)\n",
                noise, selection.windows[0].lambda, rms, at_default, best, selection.seconds,
                default_fit.total_seconds, 1 + selection.seconds / default_fit.total_seconds);
    EXPECT_LE(rms, 1.1 * at_default) << "noise " << noise << " mm";
    if (rms <= 1.1 * best) ++near_best;
    if (rms < at_default) ++better_than_default;
  }
  std::printf("within 10 %% of the best fixed lambda at %d of 3 noise levels, better than the default at %d\n",
              near_best, better_than_default);
  EXPECT_EQ(near_best, 3);
  EXPECT_GE(better_than_default, 2);
}

}  // namespace
}  // namespace wavefit::core
