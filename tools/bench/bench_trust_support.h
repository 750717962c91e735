#pragma once

// bench_trust's clips and measures: the shipped performer, its observations of a synthetic
// capture, wavefit's default fit options, and the error of a fit against the capture's truth.
// WAVEFIT_SOURCE_DIR is the checkout (a compile definition of the bench).

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/analysis/linearized_fit.h"
#include "core/fit/fit.h"
#include "core/fit/model_files.h"
#include "core/io/marker_matching.h"
#include "core/synth/synth.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/urdf_loader.h"
#include "residuals/joint_soft_limit.h"

namespace wavefit::bench {

inline std::vector<double> Numbers(const std::string& text) {
  std::vector<double> out;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) out.push_back(std::stod(item));
  return out;
}

[[noreturn]] inline void Die(const std::string& message) {
  std::fprintf(stderr, "bench_trust: %s\n", message.c_str());
  std::exit(1);
}

inline bool ParseDataWeights(const std::string& text, core::DataWeights* weights) {
  if (text == "fit") *weights = core::DataWeights::kFit;
  else if (text == "scale") *weights = core::DataWeights::kLossScale;
  else if (text == "raw") *weights = core::DataWeights::kRawLoss;
  else return false;
  return true;
}

inline kinematics::Model Performer() {
  kinematics::Model model;
  std::string error;
  const std::string root = WAVEFIT_SOURCE_DIR;
  if (!kinematics::LoadUrdf(root + "/configs/models/performer.urdf", &model, &error) ||
      !core::LoadMarkerSet(root + "/configs/markersets/performer_cmu41.csv", &model, &error)) {
    Die(error);
  }
  return model;
}

inline core::Observations ObservationsOf(const kinematics::Model& model, const io::MarkerData& data) {
  std::vector<std::string> names;
  for (const auto& marker : model.markers()) names.push_back(marker.name);
  io::MarkerMatch match;
  core::Observations observations;
  std::string error;
  if (!io::MatchMarkers(data, names, {}, &match, &error) ||
      !core::MakeObservations(model, data, match, &observations, &error)) {
    Die(error);
  }
  return observations;
}

inline core::FitOptions DefaultOptions() {
  core::FitOptions options;
  options.terms = {std::make_shared<residuals::JointSoftLimitTerm>(residuals::JointSoftLimitOptions{})};
  return options;
}

inline double JointRmsDeg(const core::Trajectory& trajectory, const core::SynthCapture& capture) {
  const Eigen::MatrixXd q = trajectory.Evaluate(capture.times, 0);
  const Eigen::MatrixXd error = (q - capture.truth).rightCols(q.cols() - 6);
  return std::sqrt(error.squaredNorm() / error.size()) * 180 / M_PI;
}

// The noise-free marker positions of the truth, per frame (all markers, occluded ones too).
inline std::vector<std::vector<Eigen::Vector3d>> TrueMarkers(const kinematics::Model& model,
                                                             const core::SynthCapture& capture) {
  std::vector<std::vector<Eigen::Vector3d>> markers(capture.times.size());
  for (size_t k = 0; k < markers.size(); ++k) {
    kinematics::MarkerPositions(model, capture.truth.row(static_cast<Eigen::Index>(k)).transpose(), &markers[k]);
  }
  return markers;
}

// RMS distance of the trajectory's model markers from the noise-free true ones, over every
// frame and marker, mm: the best any criterion computed from the markers could aim at.
inline double MarkerTruthRmsMm(const kinematics::Model& model,
                               const core::Trajectory& trajectory,
                               const core::SynthCapture& capture,
                               const std::vector<std::vector<Eigen::Vector3d>>& truth) {
  const Eigen::MatrixXd q = trajectory.Evaluate(capture.times, 0);
  std::vector<Eigen::Vector3d> p_WM;
  double sum = 0;
  int count = 0;
  for (int k = 0; k < q.rows(); ++k) {
    kinematics::MarkerPositions(model, q.row(k).transpose(), &p_WM);
    for (size_t m = 0; m < p_WM.size(); ++m) {
      sum += (p_WM[m] - truth[k][m]).squaredNorm();
      ++count;
    }
  }
  return std::sqrt(sum / std::max(count, 1)) * 1e3;
}

// CPU seconds of the process: the machine is shared, so wall time says little about cost.
inline double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

}  // namespace wavefit::bench
