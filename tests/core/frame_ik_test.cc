#include "core/fit/frame_ik.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/fit/fit_errors.h"
#include "core/synth/synth.h"
#include "tests/core/fit_test_support.h"

namespace wavefit::core {
namespace {

using testing::ObservationsOf;
using testing::Performer;

TEST(SolveFrameIk, RecoversEachFrameOfANoiselessClip) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 1;
  synth.seed = 11;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  FrameIkResult result;
  ASSERT_TRUE(SolveFrameIk(model, observations, FrameIkOptions(), &result, &error)) << error;
  ASSERT_EQ(result.poses.rows(), observations.num_frames());
  ASSERT_EQ(result.poses.cols(), model.num_dofs());
  const Eigen::MatrixXd joints = (result.poses - capture.truth).rightCols(model.num_dofs() - 6);
  EXPECT_LT(std::sqrt(joints.squaredNorm() / joints.size()) * 180 / M_PI, 0.05);
  EXPECT_GT(result.iterations, observations.num_frames());
  EXPECT_TRUE(result.underdetermined_frames.empty());
  ASSERT_EQ(result.errors.per_frame_rms_m.size(), static_cast<size_t>(observations.num_frames()));
  EXPECT_NEAR(ComputeFitErrors(model, observations, result.poses).marker_rms_m, 0, 1e-5);
}

TEST(SolveFrameIk, FillsAndReportsFramesWithoutTheMarkersOfALimb) {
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
  FrameIkResult result;
  ASSERT_TRUE(SolveFrameIk(model, observations, FrameIkOptions(), &result, &error)) << error;
  EXPECT_NEAR(result.underdetermined_frames.size(), 0.4 * 60, 2);
  EXPECT_EQ(result.underdetermined_frames, UnderdeterminedFrames(model, observations));
  // Filled, not left at the last pose: the poses are finite and continuous through the gap.
  EXPECT_TRUE(result.poses.allFinite());
  const std::vector<std::vector<bool>> determined = DeterminedDofs(model, observations);
  const int k = result.underdetermined_frames[result.underdetermined_frames.size() / 2];
  int undetermined = 0;
  for (int dof = 0; dof < model.num_dofs(); ++dof) undetermined += determined[k][dof] ? 0 : 1;
  EXPECT_GT(undetermined, 0);
  EXPECT_LT(undetermined, model.num_dofs() - 6) << "one limb, not the whole body";
}

TEST(SolveFrameIk, RejectsBadOptionsAndUnplaceableBases) {
  const kinematics::Model model = Performer();
  Observations observations;
  observations.times = {0, 0.1};
  observations.rate = 10;
  observations.frame_begin = {0, 0, 0};
  FrameIkOptions options;
  options.restarts = -1;
  FrameIkResult result;
  std::string error;
  EXPECT_FALSE(
      SolveFrameIk(model, observations, options, Eigen::MatrixXd::Zero(2, 6), &result, &error));
  EXPECT_NE(error.find("restarts"), std::string::npos) << error;
  EXPECT_FALSE(SolveFrameIk(
      model, observations, FrameIkOptions(), Eigen::MatrixXd::Zero(1, 6), &result, &error));
  EXPECT_NE(error.find("base_poses"), std::string::npos) << error;
  EXPECT_FALSE(SolveFrameIk(model, observations, FrameIkOptions(), &result, &error));
  EXPECT_NE(error.find("3 visible markers"), std::string::npos) << error;
}

}  // namespace
}  // namespace wavefit::core
