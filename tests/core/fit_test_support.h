#pragma once

// Helpers shared by the solver tests.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/fit/fit.h"
#include "core/fit/model_files.h"
#include "core/fit/trajectory.h"
#include "core/io/marker_matching.h"
#include "core/synth/synth.h"
#include "kinematics/urdf_loader.h"
#include "residuals/joint_soft_limit.h"
#include "tests/test_paths.h"

namespace wavefit::testing {

/// RMS over frames and joint DOFs (6...) of the fitted minus the true angles, degrees.
inline double JointRmsDeg(const core::Trajectory& trajectory, const core::SynthCapture& capture) {
  const Eigen::MatrixXd q = trajectory.Evaluate(capture.times, 0);
  const Eigen::MatrixXd error = (q - capture.truth).rightCols(q.cols() - 6);
  return std::sqrt(error.squaredNorm() / error.size()) * 180 / M_PI;
}

/// The shipped performer (38 DOF) with the CMU 41-marker set.
inline kinematics::Model Performer() {
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdf(SourcePath("configs/models/performer.urdf"), &model, &error)) << error;
  EXPECT_TRUE(core::LoadMarkerSet(SourcePath("configs/markersets/performer_cmu41.csv"), &model, &error))
      << error;
  return model;
}

/// The observations of `data` for `model`, matched by name (the test fails on a mismatch).
inline core::Observations ObservationsOf(const kinematics::Model& model, const io::MarkerData& data) {
  std::vector<std::string> names;
  for (const auto& m : model.markers()) names.push_back(m.name);
  io::MarkerMatch match;
  std::string error;
  EXPECT_TRUE(io::MatchMarkers(data, names, {}, &match, &error)) << error;
  core::Observations observations;
  EXPECT_TRUE(core::MakeObservations(model, data, match, &observations, &error)) << error;
  return observations;
}

/// The residual terms `wavefit fit` adds by default: the joint soft limits, default options.
inline std::vector<std::shared_ptr<const residuals::ResidualTerm>> DefaultTerms() {
  return {std::make_shared<residuals::JointSoftLimitTerm>(residuals::JointSoftLimitOptions{})};
}

}  // namespace wavefit::testing
