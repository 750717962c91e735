#include "core/fit/basis_problem.h"

#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/fit/adaptive_fit.h"
#include "core/fit/fit.h"
#include "core/fit/fit_errors.h"
#include "core/fit/initial_guess.h"
#include "core/synth/synth.h"
#include "kinematics/forward_kinematics.h"
#include "residuals/body_path.h"
#include "tests/core/fit_test_support.h"

namespace wavefit::core {
namespace {

using testing::ObservationsOf;
using testing::Performer;

struct Clip {
  kinematics::Model model = Performer();
  SynthCapture capture;
  Observations observations;
};

Clip MakeClip(double seconds, double noise_mm, uint32_t seed) {
  Clip clip;
  SynthOptions synth;
  synth.duration_s = seconds;
  synth.noise_mm = noise_mm;
  synth.seed = seed;
  std::string error;
  EXPECT_TRUE(SynthesizeCapture(clip.model, synth, &clip.capture, &error)) << error;
  clip.observations = ObservationsOf(clip.model, clip.capture.markers);
  return clip;
}

// The truth projected onto a basis: the start a solve should not move far from.
Eigen::MatrixXd TruthCoefficients(const Clip& clip, const basis::MultiresolutionBasis& basis) {
  return InitialCoefficients(
      clip.model, basis, clip.observations.NormalisedTimes(), clip.capture.truth);
}

TEST(BasisProblem, SolvesEquation5FromTheTermsAdded) {
  const Clip clip = MakeClip(1.0, 0.5, 3);
  basis::MultiresolutionBasis basis(3, 5, 5);
  BasisProblem problem(
      clip.model, clip.observations, basis, TruthCoefficients(clip, basis), BasisProblemOptions());
  EXPECT_GT(problem.AddObservations(), 0);
  EXPECT_GT(problem.AddSmoothnessPrior(3, 1e-11), 0);
  EXPECT_EQ(problem.AddSmoothnessPrior(1, 0), 0) << "a zero weight adds nothing";
  SolveSummary summary;
  problem.Solve(FitOptions().solver.ceres, &summary);
  EXPECT_EQ(summary.termination, "CONVERGENCE");
  const BasisTrajectory trajectory = problem.trajectory();
  const FitErrors errors = ComputeFitErrors(clip.model, clip.observations, trajectory);
  // 0.5 mm noise per coordinate: the fit explains the data down to the noise.
  EXPECT_LT(errors.marker_rms_m, 1.2e-3);
  EXPECT_GT(errors.marker_rms_m, 0.5e-3);
  EXPECT_EQ(problem.coefficients().rows(), basis.num_active());
}

TEST(BasisProblem, LiftedSolveReachesTheSameMinimumAndReturnsOriginalCoefficients) {
  const Clip clip = MakeClip(1.0, 0.5, 4);
  basis::MultiresolutionBasis basis(3, 3, 5);
  for (int index = 0; index < 8; ++index)
    basis.AddWavelet(3, index);  // level 3 complete: lifts to V^4
  Eigen::MatrixXd solved[2];
  for (int lift = 0; lift <= 1; ++lift) {
    BasisProblemOptions options;
    options.lift_complete_levels = lift == 1;
    BasisProblem problem(
        clip.model, clip.observations, basis, TruthCoefficients(clip, basis), options);
    EXPECT_EQ(problem.solve_basis().num_active(), lift ? 4 * 4 + 3 : basis.num_active());
    problem.AddObservations();
    problem.AddSmoothnessPrior(3, 1e-11);
    ceres::Solver::Options solver = FitOptions().solver.ceres;
    solver.function_tolerance = 1e-14;
    solver.gradient_tolerance = 1e-14;
    solver.parameter_tolerance = 1e-14;
    SolveSummary summary;
    problem.Solve(solver, &summary);
    solved[lift] = problem.coefficients();
  }
  ASSERT_EQ(solved[1].rows(), basis.num_active());
  EXPECT_LT((solved[0] - solved[1]).cwiseAbs().maxCoeff(), 1e-6);
}

// A term with a parameter block of its own: h, the mean height of the pelvis over the frames
// (residual z_k - h per frame, read from the kinematics cache).
class MeanBaseHeight : public residuals::ResidualTerm {
 public:
  std::string name() const override { return "mean_base_height"; }
  int AddTo(const residuals::TermContext& context) const override {
    double* h = context.AddParameterBlock("mean_base_height", {0.0});
    for (int k = 0; k < context.observations->num_frames(); ++k) {
      context.problem->AddResidualBlock(new Residual(context.kinematics, k), nullptr, h);
    }
    return context.observations->num_frames();
  }

 private:
  class Residual : public ceres::SizedCostFunction<1, 1> {
   public:
    Residual(const residuals::FrameKinematics* cache, int frame) : cache_(cache), frame_(frame) {}
    bool Evaluate(double const* const* h, double* residual, double** jacobians) const override {
      residual[0] = 1e-3 * (cache_->data(frame_).X_WB[0].translation().z() - h[0][0]);
      if (jacobians != nullptr && jacobians[0] != nullptr) jacobians[0][0] = -1e-3;
      return true;
    }

   private:
    const residuals::FrameKinematics* cache_;
    int frame_;
  };
};

TEST(BasisProblem, TermsSeeTheKinematicsAndKeepParametersOfTheirOwn) {
  const Clip clip = MakeClip(1.0, 0.5, 5);
  FitOptions options;
  options.terms = {std::make_shared<MeanBaseHeight>()};
  options.refinement.max_rounds = 2;
  FitResult result;
  std::string error;
  ASSERT_TRUE(FitTrajectory(clip.model, clip.observations, options, &result, &error)) << error;
  ASSERT_EQ(result.term_parameters.count("mean_base_height"), 1u);
  const Eigen::MatrixXd q = result.trajectory->Evaluate(clip.observations.times, 0);
  const double mean_z = q.col(5).mean();  // base_z
  EXPECT_NEAR(result.term_parameters.at("mean_base_height")[0], mean_z, 1e-4);
}

TEST(BasisProblem, BodyPathTermPullsABodyPointAlongItsPath) {
  const Clip clip = MakeClip(1.0, 0.5, 6);
  // The left hand's origin on the true motion, 4 cm higher: a target the markers disagree with.
  const std::string link = "l_hand";
  const kinematics::LinkFrame* frame = clip.model.FindLink(link);
  ASSERT_NE(frame, nullptr) << "the performer has no " << link;
  residuals::BodyPathOptions path;
  path.link = link;
  path.weight = 30;
  kinematics::ModelData data(clip.model);
  for (int k = 0; k < clip.observations.num_frames(); ++k) {
    kinematics::ForwardKinematics(clip.model, clip.capture.truth.row(k).transpose(), &data);
    path.times.push_back(clip.observations.times[k]);
    path.p_WT.push_back(data.X_WB[frame->body] * frame->X_BL.translation() +
                        Eigen::Vector3d(0, 0, 0.04));
  }
  std::string path_error;
  ASSERT_TRUE(path.IsValid(&path_error)) << path_error;
  auto mean_offset = [&](const FitResult& result) {
    const Eigen::MatrixXd q = result.trajectory->Evaluate(clip.observations.times, 0);
    double sum = 0;
    for (int k = 0; k < clip.observations.num_frames(); ++k) {
      kinematics::ForwardKinematics(clip.model, q.row(k).transpose(), &data);
      sum += (data.X_WB[frame->body] * frame->X_BL.translation() - path.p_WT[k]).norm();
    }
    return sum / clip.observations.num_frames();
  };
  FitOptions plain;
  plain.refinement.max_rounds = 2;
  FitOptions pulled = plain;
  pulled.terms = {std::make_shared<residuals::BodyPathTerm>(path)};
  FitResult without, with;
  std::string error;
  ASSERT_TRUE(FitTrajectory(clip.model, clip.observations, plain, &without, &error)) << error;
  ASSERT_TRUE(FitTrajectory(clip.model, clip.observations, pulled, &with, &error)) << error;
  const double before = mean_offset(without), after = mean_offset(with);
  EXPECT_NEAR(before, 0.04, 0.005) << "without the term the hand follows its markers";
  EXPECT_LT(after, 0.5 * before) << "the term pulls the hand towards its path";
}

}  // namespace
}  // namespace wavefit::core
