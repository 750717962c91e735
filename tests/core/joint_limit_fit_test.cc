// Soft joint limits in the batch fit: a capture whose true motion leaves a joint's range is fitted
// inside the range (within 0.5 deg at a 500 Hz control rate) with the plug-in, and not without it.

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>

#include "core/fit/fit.h"
#include "core/fit/model_files.h"
#include "core/io/marker_matching.h"
#include "core/synth/synth.h"
#include "kinematics/urdf_loader.h"
#include "residuals/joint_velocity_limit.h"
#include "tests/core/fit_test_support.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

using testing::SourcePath;

kinematics::Model LoadPerformer(const std::string& urdf_text) {
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdfString(urdf_text, "performer.urdf", kinematics::UrdfOptions(), &model, &error,
                                         nullptr))
      << error;
  EXPECT_TRUE(core::LoadMarkerSet(SourcePath("configs/markersets/performer_cmu41.csv"), &model, &error))
      << error;
  return model;
}

TEST(JointLimitFit, SoftLimitsKeepTheTrajectoryInsideANarrowedRange) {
  std::ifstream in(SourcePath("configs/models/performer.urdf"));
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string original = buffer.str();
  const kinematics::Model truth_model = LoadPerformer(original);
  SynthOptions synth;
  synth.duration_s = 2;
  synth.noise_mm = 0.5;
  synth.amplitude = 0.8;
  synth.seed = 6;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(truth_model, synth, &capture, &error)) << error;
  const int dof = truth_model.FindDof("r_elbow_flexion");
  ASSERT_GE(dof, 0);
  const double truth_max = capture.truth.col(dof).maxCoeff();
  // The robot's elbow stops 10 degrees short of what the performer did.
  const double upper = truth_max - 10 * M_PI / 180;
  const std::string old_limit = "<limit lower=\"-0.0873\" upper=\"2.6180\"";
  const size_t joint = original.find("<joint name=\"r_elbow_flexion\"");
  const size_t at = original.find(old_limit, joint);
  ASSERT_NE(at, std::string::npos);
  std::string narrowed = original;
  narrowed.replace(at, old_limit.size(), "<limit lower=\"-0.0873\" upper=\"" + std::to_string(upper) + "\"");
  const kinematics::Model model = LoadPerformer(narrowed);
  ASSERT_NEAR(model.dof_limits(dof).upper, upper, 1e-6);

  const Observations observations = testing::ObservationsOf(model, capture.markers);
  std::vector<double> control_times;
  for (double t = 0; t <= observations.duration(); t += 1.0 / 500) control_times.push_back(t);

  auto worst_excess_deg = [&](bool soft) {
    FitOptions options;
    if (soft) options.terms = testing::DefaultTerms();  // soft limits, weight 100, margin 1 deg
    EXPECT_EQ(options.terms.size(), soft ? 1u : 0u);
    FitResult result;
    std::string fit_error;
    EXPECT_TRUE(FitTrajectory(model, observations, options, &result, &fit_error)) << fit_error;
    const Eigen::VectorXd q = result.trajectory->Evaluate(control_times, 0).col(dof);
    return (q.maxCoeff() - upper) * 180 / M_PI;
  };
  const double soft = worst_excess_deg(true);
  const double free = worst_excess_deg(false);
  RecordProperty("soft_excess_deg", std::to_string(soft));
  RecordProperty("unconstrained_excess_deg", std::to_string(free));
  EXPECT_LT(soft, 0.5);
  EXPECT_GT(free, 0.5);
}

// A robot slower than the performer: every velocity limit of the performer's URDF cut to 3 rad/s, while the capture's fast bumps (0.8 rad in 0.2 s) reach about 5. With the velocity term
// the fitted trajectory stays near the limit at a 500 Hz control rate; without it, it follows the
// capture past it.
TEST(JointLimitFit, SoftVelocityLimitsKeepJointSpeedsNearTheUrdfLimit) {
  std::ifstream in(SourcePath("configs/models/performer.urdf"));
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  const std::regex velocity("velocity=\"[0-9.]+\"");
  ASSERT_GT(std::distance(std::sregex_iterator(text.begin(), text.end(), velocity), std::sregex_iterator()), 20);
  text = std::regex_replace(text, velocity, "velocity=\"3\"");
  const kinematics::Model model = LoadPerformer(text);
  SynthOptions synth;
  synth.duration_s = 2;
  synth.noise_mm = 0.5;
  synth.fast_movements = 2;
  synth.fast_duration_s = 0.2;
  synth.seed = 3;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = testing::ObservationsOf(model, capture.markers);
  std::vector<double> control_times;
  for (double t = observations.start_time(); t <= observations.start_time() + observations.duration(); t += 1.0 / 500) {
    control_times.push_back(t);
  }
  // The worst |q'| / limit over the joints with velocity limits.
  auto worst_speed_ratio = [&](bool limited) {
    FitOptions options;
    options.terms = testing::DefaultTerms();
    if (limited) {
      residuals::JointVelocityLimitOptions velocity;
      velocity.weight = 10;
      velocity.sample_rate_hz = 500;
      options.terms.push_back(std::make_shared<residuals::JointVelocityLimitTerm>(velocity));
    }
    FitResult result;
    std::string fit_error;
    EXPECT_TRUE(FitTrajectory(model, observations, options, &result, &fit_error)) << fit_error;
    const Eigen::MatrixXd v = result.trajectory->Evaluate(control_times, 1);
    double worst = 0;
    for (int dof = 6; dof < model.num_dofs(); ++dof) {
      if (!model.dof_limits(dof).has_velocity) continue;
      worst = std::max(worst, v.col(dof).cwiseAbs().maxCoeff() / model.dof_limits(dof).velocity);
    }
    return worst;
  };
  const double free = worst_speed_ratio(false);
  const double limited = worst_speed_ratio(true);
  RecordProperty("unconstrained_speed_ratio", std::to_string(free));
  RecordProperty("limited_speed_ratio", std::to_string(limited));
  EXPECT_GT(free, 1.2) << "the capture's bumps are faster than the limit: the test checks nothing";
  EXPECT_LT(limited, 1.02);
}

TEST(JointVelocityLimitOptions, RejectsOutOfRangeValues) {
  residuals::JointVelocityLimitOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.margin = 1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error.rfind("margin", 0), 0u) << error;
  options = residuals::JointVelocityLimitOptions();
  options.weight = 0;
  EXPECT_FALSE(options.IsValid(&error));
  options = residuals::JointVelocityLimitOptions();
  options.acceleration = -1;
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace wavefit::core
