#include "core/fit/fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/fit/adaptive_fit.h"
#include "core/fit/fit_errors.h"
#include "core/fit/model_files.h"
#include "core/io/c3d_reader.h"
#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"
#include "core/synth/synth.h"
#include "kinematics/scaling.h"
#include "kinematics/urdf_loader.h"
#include "tests/core/fit_test_support.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

using testing::DefaultTerms;
using testing::ObservationsOf;
using testing::Performer;
using testing::SourcePath;

double JointRmsDeg(const FitResult& result, const SynthCapture& capture) {
  return testing::JointRmsDeg(*result.trajectory, capture);
}

FitResult Fit(const kinematics::Model& model, const Observations& observations, FitOptions options) {
  FitResult result;
  std::string error;
  EXPECT_TRUE(FitTrajectory(model, observations, options, &result, &error)) << error;
  return result;
}

// 3 s at 60 Hz, 1 mm noise, occlusion gaps (about 4 % missing), seed 21.
SynthCapture NoisyCapture(const kinematics::Model& model) {
  SynthOptions synth;
  synth.duration_s = 3;
  synth.rate_hz = 60;
  synth.noise_mm = 1;
  synth.occlusion_rate = 0.2;
  synth.seed = 21;
  SynthCapture capture;
  std::string error;
  EXPECT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  return capture;
}

TEST(StartBasis, DefaultLevelKeepsTheCoarseKnotsAtMostAnEighthOfASecondApartAnExplicitOneShifts) {
  FitOptions options;
  ASSERT_EQ(options.basis.coarse_level, BasisOptions::kCoarseLevelFromDuration);
  for (double duration : {0.3, 1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 60.0}) {
    const basis::MultiresolutionBasis basis = StartBasis(options, duration);
    const double spacing = duration / (1 << basis.coarse_level());
    EXPECT_LE(spacing, 5.0 / 64 + 1e-12) << duration;
    EXPECT_GT(2 * spacing, 5.0 / 64) << duration << ": one level coarser would do";
    EXPECT_GE(basis.max_level(), basis.coarse_level());
  }
  EXPECT_EQ(StartBasis(options, 5.0).coarse_level(), 6);
  EXPECT_EQ(StartBasis(options, 1.0).coarse_level(), 4);
  FitOptions explicit_level;
  explicit_level.basis.coarse_level = 3;
  EXPECT_EQ(StartBasis(explicit_level, 2.0).coarse_level(), 3);
  EXPECT_EQ(StartBasis(explicit_level, 20.0).coarse_level(), 5);
  EXPECT_EQ(StartBasis(explicit_level, 20.0).max_level(), 10);
  std::string error;
  FitOptions shallow;
  shallow.basis.max_level = 5;
  EXPECT_FALSE(shallow.IsValid(&error)) << "max_level is for 5 s, which starts at level 6";
  explicit_level.basis.coarse_level = -2;
  EXPECT_FALSE(explicit_level.IsValid(&error));
  EXPECT_NE(error.find("coarse_level must be 0..12"), std::string::npos) << error;
}

TEST(FitTrajectory, NoiselessCompleteClipIsRecovered) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 2;
  synth.rate_hz = 60;
  synth.seed = 4;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  FitOptions options;
  options.prior.lambda = 1e-14;
  // From the 11 B-splines of level 3, which cannot fit the motion: the loop must add the
  // wavelets that recover it.
  options.basis.coarse_level = 3;
  const FitResult result = Fit(model, observations, options);
  const FitErrors errors = ComputeFitErrors(model, observations, *result.trajectory);
  EXPECT_LT(errors.marker_rms_m, 0.1e-3);
  EXPECT_LT(JointRmsDeg(result, capture), 0.1);
  EXPECT_GT(result.rounds.size(), 1u) << "the adaptive loop added no wavelets";
}

TEST(FitTrajectory, BatchBeatsSequentialUnderNoiseAndOcclusion) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 3;
  synth.rate_hz = 60;
  synth.noise_mm = 1;
  synth.occlusion_rate = 1.0;  // with 0.2 s gaps: about 17 % missing, plus the dropout
  synth.limb_dropouts = 1;
  synth.dropout_s = 0.5;
  synth.seed = 8;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  const double missing = 1.0 - observations.list.size() / double(observations.num_frames() * model.num_markers());
  EXPECT_GT(missing, 0.15);
  FitOptions wavelet;
  wavelet.terms = DefaultTerms();
  ASSERT_FALSE(wavelet.terms.empty());
  FitOptions sequential;
  sequential.method = Method::kSequential;
  const double wavelet_rms = JointRmsDeg(Fit(model, observations, wavelet), capture);
  const double sequential_rms = JointRmsDeg(Fit(model, observations, sequential), capture);
  RecordProperty("wavelet_joint_rms_deg", std::to_string(wavelet_rms));
  RecordProperty("sequential_joint_rms_deg", std::to_string(sequential_rms));
  EXPECT_LT(wavelet_rms, sequential_rms);
}

TEST(FitTrajectory, LiftedBasisReachesTheSameMinimum) {
  // Solving complete wavelet levels as the B-splines of V^J changes the coordinates, not the
  // problem: with the same active set, converged solves give the same trajectory.
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 2;
  synth.rate_hz = 60;
  synth.noise_mm = 1;
  synth.seed = 12;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  FitOptions options;
  options.basis.coarse_level = 3;
  options.refinement.max_rounds = 2;  // round 1 adds every level-3 wavelet (the error is large everywhere)
  options.solver.ceres.max_num_iterations = 200;
  options.solver.ceres.function_tolerance = 1e-12;
  options.solver.ceres.gradient_tolerance = 1e-14;
  options.solver.ceres.parameter_tolerance = 1e-12;
  FitOptions plain = options;
  plain.basis.lift_complete_levels = false;
  const FitResult lifted_result = Fit(model, observations, options);
  const FitResult plain_result = Fit(model, observations, plain);
  ASSERT_EQ(lifted_result.rounds.size(), 2u);
  ASSERT_EQ(lifted_result.rounds[1].functions_per_level, plain_result.rounds[1].functions_per_level);
  ASSERT_GE(lifted_result.rounds[1].functions_per_level.size(), 2u);
  EXPECT_EQ(lifted_result.rounds[1].functions_per_level[1], 8) << "level 3 not complete: nothing lifted";
  EXPECT_NEAR(lifted_result.final_cost, plain_result.final_cost, 1e-6 * plain_result.final_cost);
  const Eigen::MatrixXd a = lifted_result.trajectory->Evaluate(capture.times, 0);
  const Eigen::MatrixXd b = plain_result.trajectory->Evaluate(capture.times, 0);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(FitTrajectory, RefiningOnTheInitialGuessSavesSolvesNotAccuracy) {
  const kinematics::Model model = Performer();
  const SynthCapture capture = NoisyCapture(model);
  const Observations observations = ObservationsOf(model, capture.markers);
  // From a coarse start, where refining on the initial guess has rounds to save.
  FitOptions plain;
  plain.basis.coarse_level = 3;
  plain.refinement.refine_initial_guess = false;
  FitOptions refined = plain;
  refined.refinement.refine_initial_guess = true;
  const FitResult a = Fit(model, observations, refined);
  const FitResult b = Fit(model, observations, plain);
  // Round 0 already holds wavelets, and the fit needs fewer rounds and Ceres iterations.
  EXPECT_GT(a.rounds.front().functions_per_level.size(), 1u);
  EXPECT_EQ(b.rounds.front().functions_per_level.size(), 1u);
  EXPECT_LT(a.rounds.size(), b.rounds.size());
  EXPECT_LT(a.iterations, b.iterations / 2);
  const double rms_a = ComputeFitErrors(model, observations, *a.trajectory).marker_rms_m;
  const double rms_b = ComputeFitErrors(model, observations, *b.trajectory).marker_rms_m;
  EXPECT_LT(rms_a, 1.03 * rms_b);
  EXPECT_LT(JointRmsDeg(a, capture), 1.1 * JointRmsDeg(b, capture));
}

TEST(FitTrajectory, CappedRoundsEndWithAPolishToConvergence) {
  const kinematics::Model model = Performer();
  const SynthCapture capture = NoisyCapture(model);
  const Observations observations = ObservationsOf(model, capture.markers);
  // From a coarse start, whose first rounds are the ones the cap is for.
  FitOptions full;
  full.basis.coarse_level = 3;
  full.refinement.round_iterations = 0;
  const FitResult b = Fit(model, observations, full);
  const double rms_b = ComputeFitErrors(model, observations, *b.trajectory).marker_rms_m;
  bool polished = false;
  for (int cap : {1, 2}) {
    FitOptions capped = full;
    capped.refinement.round_iterations = cap;
    const FitResult a = Fit(model, observations, capped);
    ASSERT_GE(a.rounds.size(), 2u);
    // Rounds on the coarse B-splines and at most one wavelet level are capped; a capped round
    // that added nothing is re-solved on the same basis to convergence.
    int capped_rounds = 0;
    for (size_t r = 0; r + 1 < a.rounds.size(); ++r) {
      if (a.rounds[r].functions_per_level.size() > 2) continue;
      ++capped_rounds;
      EXPECT_LE(a.rounds[r].iterations, cap) << "round " << r;
      const RoundSummary& next = a.rounds[r + 1];
      if (a.rounds[r].termination == "NO_CONVERGENCE" && next.added == 0 && next.removed == 0 &&
          next.functions_per_level == a.rounds[r].functions_per_level) {
        polished = true;
      }
    }
    EXPECT_GE(capped_rounds, 2) << cap;
    // The fit never ends on a solve stopped by the cap.
    const RoundSummary& last = a.rounds.back();
    EXPECT_FALSE(last.iterations >= cap && last.termination == "NO_CONVERGENCE") << cap;
    EXPECT_LT(a.iterations, b.iterations);
    const double rms_a = ComputeFitErrors(model, observations, *a.trajectory).marker_rms_m;
    EXPECT_LT(rms_a, 1.03 * rms_b) << cap;
    EXPECT_LT(JointRmsDeg(a, capture), 1.1 * JointRmsDeg(b, capture)) << cap;
  }
  if (!polished) std::printf("no capped round was re-solved on its own basis in this clip\n");
}

TEST(FitTrajectory, ACappedRoundThatAddsNothingIsSolvedAgainUncapped) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 2;
  synth.rate_hz = 30;
  synth.seed = 3;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  FitOptions options;
  options.refinement.round_iterations = 1;
  options.refinement.tolerance_m = 1.0;  // every frame fits: nothing to add
  const FitResult result = Fit(model, observations, options);
  ASSERT_EQ(result.rounds.size(), 2u);
  EXPECT_EQ(result.rounds[0].iterations, 1);
  EXPECT_EQ(result.rounds[0].termination, "NO_CONVERGENCE");
  EXPECT_EQ(result.rounds[1].functions_per_level, result.rounds[0].functions_per_level);
  EXPECT_EQ(result.rounds[1].added, 0);
  EXPECT_GT(result.rounds[1].iterations, 1);
  EXPECT_LT(result.rounds[1].cost, result.rounds[0].cost);
}

TEST(FitTrajectory, ResultIsTheBestRoundWhenARemovalRoundEndsWorse) {
  // Noiseless 8 s clip: the last round removes 70 small wavelets and ends about 8 % worse in
  // marker RMS than the round before; the result must be that earlier round's solution.
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 8;
  synth.rate_hz = 60;
  synth.seed = 5;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  // Without the robust loss the rounds' marker RMS is over every observation, as here.
  FitOptions options;
  options.marker_loss.type = LossType::kNone;
  const FitResult result = Fit(model, observations, options);
  ASSERT_GE(result.rounds.size(), 2u);
  double best = result.rounds.front().marker_rms_m;
  for (const RoundSummary& round : result.rounds) best = std::min(best, round.marker_rms_m);
  ASSERT_GT(result.rounds.back().marker_rms_m, 1.01 * best) << "the case this test is for did not occur";
  EXPECT_LT(result.best_round, static_cast<int>(result.rounds.size()) - 1);
  EXPECT_DOUBLE_EQ(result.rounds[result.best_round].marker_rms_m, best);
  EXPECT_NEAR(ComputeFitErrors(model, observations, *result.trajectory).marker_rms_m, best, 1e-9);
}

TEST(FitTrajectory, AddedWaveletsConcentrateOnTheFastMovement) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 4;
  synth.rate_hz = 60;
  synth.bandwidth_hz = 0.25;  // slow everywhere but for the bump
  synth.fast_movements = 1;
  synth.fast_duration_s = 0.25;
  synth.noise_mm = 0.5;  // refinement is driven by error above the noise
  synth.seed = 12;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const auto description = nlohmann::json::parse(capture.description_json);
  const double start = description["fast_movements"][0]["start_s"];
  const double length = description["fast_movements"][0]["duration_s"];
  const Observations observations = ObservationsOf(model, capture.markers);
  const FitResult result = Fit(model, observations, FitOptions());
  const auto* trajectory = dynamic_cast<const BasisTrajectory*>(result.trajectory.get());
  ASSERT_NE(trajectory, nullptr);
  const basis::MultiresolutionBasis* basis = &trajectory->basis();
  // Wavelets finer than the coarse level's first wavelet level should sit near the bump.
  int fine = 0, near = 0;
  const double duration = observations.duration();
  for (int a = 0; a < basis->num_active(); ++a) {
    const auto& id = basis->active()[a];
    if (!id.is_wavelet || id.level <= basis->coarse_level()) continue;
    const auto support = basis->Support(a);
    const double centre = 0.5 * (support.first + support.second) * duration;
    ++fine;
    if (centre > start - 0.5 && centre < start + length + 0.5) ++near;
  }
  ASSERT_GT(fine, 0);
  EXPECT_GT(near, 0.6 * fine) << near << " of " << fine << " fine wavelets near the bump at " << start << " s";
}

// A performer whose bones are all 10 % longer than the subject's: every frame stays centimetres
// above the noise whatever the trajectory, so finer wavelets would chase model error.
TEST(FitTrajectory, ModelErrorStopsTheLoopAfterAtMostOneRoundThatAddsWavelets) {
  const kinematics::Model truth = Performer();
  const SynthCapture capture = NoisyCapture(truth);
  kinematics::Model model = Performer();
  std::string error;
  ASSERT_TRUE(kinematics::ScaleJointOffsets(std::vector<double>(model.num_joints(), 1.1), &model, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  for (InitialGuess guess : {InitialGuess::kSequential, InitialGuess::kRigid}) {
    FitOptions options;
    options.initial_guess = guess;
    const FitResult result = Fit(model, observations, options);
    int adding = 0;
    for (const RoundSummary& round : result.rounds) adding += round.added > 0;
    EXPECT_LE(adding, 1) << InitialGuessName(guess);
    EXPECT_GT(result.rounds.back().marker_rms_m, 0.005) << "the model error should show";
    EXPECT_FALSE(result.rounds.back().stop.empty()) << InitialGuessName(guess);
    for (size_t r = 0; r + 1 < result.rounds.size(); ++r) EXPECT_TRUE(result.rounds[r].stop.empty()) << r;
  }
}

// The paper's rule where it earns its cost: a fast movement the start basis cannot follow.
TEST(FitTrajectory, AFastMovementStillGetsTheWaveletsThatLowerItsJointError) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 4;
  synth.rate_hz = 60;
  synth.bandwidth_hz = 0.25;
  synth.fast_movements = 1;
  synth.fast_duration_s = 0.25;
  synth.noise_mm = 0.5;
  synth.seed = 12;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  const FitResult adaptive = Fit(model, observations, FitOptions());
  FitOptions start_only;
  start_only.refinement.max_rounds = 1;
  const FitResult start = Fit(model, observations, start_only);
  int added = 0;
  for (const RoundSummary& round : adaptive.rounds) added += round.added;
  // The paper's rule: every poor frame refined until a round gains less than 1 %.
  FitOptions paper;
  paper.refinement.min_gain = 0;
  const FitResult every = Fit(model, observations, paper);
  EXPECT_GT(added, 0);
  EXPECT_LT(JointRmsDeg(adaptive, capture), 0.97 * JointRmsDeg(start, capture));
  EXPECT_LT(JointRmsDeg(adaptive, capture), 1.02 * JointRmsDeg(every, capture));
}

// Threads split the per-frame work in a fixed way and Ceres sums on one: the same bytes.
TEST(FitTrajectory, TheThreadCountChangesNoOutput) {
  const kinematics::Model model = Performer();
  const SynthCapture capture = NoisyCapture(model);
  const Observations observations = ObservationsOf(model, capture.markers);
  FitOptions one;
  one.terms = DefaultTerms();
  FitOptions two = one;
  two.solver.num_threads = 2;
  const FitResult a = Fit(model, observations, one);
  const FitResult b = Fit(model, observations, two);
  ASSERT_EQ(a.rounds.size(), b.rounds.size());
  for (size_t r = 0; r < a.rounds.size(); ++r) {
    EXPECT_EQ(a.rounds[r].cost, b.rounds[r].cost) << r;
    EXPECT_EQ(a.rounds[r].iterations, b.rounds[r].iterations) << r;
  }
  EXPECT_EQ(dynamic_cast<const BasisTrajectory&>(*a.trajectory).coefficients(),
            dynamic_cast<const BasisTrajectory&>(*b.trajectory).coefficients());
}

TEST(FitTrajectory, TwoRunsGiveIdenticalOutput) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 1.5;
  synth.noise_mm = 1;
  synth.occlusion_rate = 0.5;
  synth.seed = 2;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  const FitResult a = Fit(model, observations, FitOptions());
  const FitResult b = Fit(model, observations, FitOptions());
  const auto& coefficients_a = dynamic_cast<const BasisTrajectory&>(*a.trajectory).coefficients();
  const auto& coefficients_b = dynamic_cast<const BasisTrajectory&>(*b.trajectory).coefficients();
  ASSERT_EQ(coefficients_a.rows(), coefficients_b.rows());
  EXPECT_EQ(coefficients_a, coefficients_b);
}

TEST(FitTrajectory, SequentialFillsFramesWhereALimbIsMissing) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 2;
  synth.limb_dropouts = 1;
  synth.dropout_s = 0.4;
  synth.seed = 5;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  FitOptions options;
  options.method = Method::kSequential;
  const FitResult result = Fit(model, observations, options);
  EXPECT_NEAR(result.underdetermined_frames.size(), 0.4 * 60, 2);
  EXPECT_NE(dynamic_cast<const SampledTrajectory*>(result.trajectory.get()), nullptr);
}

TEST(FitTrajectory, InvalidOptionsAreRejectedWithAMessage) {
  const kinematics::Model model = Performer();
  Observations observations;
  observations.times = {0, 1};
  observations.frame_begin = {0, 0, 0};
  FitOptions options;
  options.prior.order = 4;
  FitResult result;
  std::string error;
  EXPECT_FALSE(FitTrajectory(model, observations, options, &result, &error));
  EXPECT_NE(error.find("prior.order"), std::string::npos) << error;
  options = FitOptions();
  EXPECT_FALSE(FitTrajectory(model, observations, options, &result, &error));
  EXPECT_NE(error.find("3 visible markers"), std::string::npos) << error;
}

TEST(FitTrajectory, RealCmuCaptureFitsEndToEnd) {
  const std::string path = testing::SharedDataPath("c3d/cmu/85_02.c3d");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  const kinematics::Model model = Performer();
  io::MarkerData data;
  std::string error;
  ASSERT_TRUE(io::ReadMarkers(path, &data, &error)) << error;
  ASSERT_TRUE(io::SelectTimeWindow(0, 1.0, &data, &error)) << error;
  const Observations observations = ObservationsOf(model, data);
  for (Method method : {Method::kWavelet, Method::kBSpline, Method::kSequential}) {
    FitOptions options;
    options.method = method;
    const FitResult result = Fit(model, observations, options);
    const FitErrors errors = ComputeFitErrors(model, observations, *result.trajectory);
    // The performer model is not calibrated to subject 85: centimetres of model error remain.
    EXPECT_LT(errors.marker_rms_m, 0.05) << MethodName(method);
    EXPECT_EQ(errors.observations, 41 * observations.num_frames());
  }
}

TEST(FitTrajectory, RunningCaptureFitsAsWellAsPerFrameIk) {
  // Hamner running, uncalibrated performer: about 2 cm of model error per marker. The coarse
  // levels cannot represent a stride, so refining them gains little until a finer level
  // resolves it; the loop must neither take that for model error and stop early, nor leave the
  // batch fit worse than per-frame IK. (Without the soft joint limits the batch solve ends in a
  // worse minimum, 33 mm against 24.)
  const std::string path = testing::SharedDataPath("opensim/hamner_running/subject02_running.trc");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  kinematics::Model model;
  std::string error;
  ASSERT_TRUE(kinematics::LoadUrdf(SourcePath("configs/models/performer.urdf"), &model, &error)) << error;
  ASSERT_TRUE(core::LoadMarkerSet(SourcePath("configs/markersets/performer_hamner.csv"), &model, &error))
      << error;
  io::MarkerData data;
  ASSERT_TRUE(io::ReadMarkers(path, &data, &error)) << error;
  ASSERT_TRUE(io::SelectTimeWindow(0, 4.0, &data, &error)) << error;
  const Observations observations = ObservationsOf(model, data);
  FitOptions wavelet;  // as `wavefit fit` runs it: with the default plug-ins (soft joint limits)
  wavelet.terms = DefaultTerms();
  FitOptions sequential;
  sequential.method = Method::kSequential;
  const double wavelet_rms = ComputeFitErrors(model, observations, *Fit(model, observations, wavelet).trajectory).marker_rms_m;
  const double sequential_rms =
      ComputeFitErrors(model, observations, *Fit(model, observations, sequential).trajectory).marker_rms_m;
  RecordProperty("wavelet_marker_rms_mm", std::to_string(wavelet_rms * 1e3));
  RecordProperty("sequential_marker_rms_mm", std::to_string(sequential_rms * 1e3));
  EXPECT_LT(wavelet_rms, 1.1 * sequential_rms);
}

}  // namespace
}  // namespace wavefit::core
