#include "core/fit/internal/reweighting.h"

#include <algorithm>

#include "core/fit/fit_errors.h"
#include "core/fit/initial_guess.h"
#include "core/fit/internal/refinement.h"
#include "core/fit/internal/robust_weights.h"
#include "core/fit/trajectory.h"

namespace wavefit::core::internal {

namespace {

// Observations whose robust weight falls below this (Cauchy: residual over 3 times the scale)
// count as outliers for the refinement rules.
constexpr double kInlierWeight = 0.1;

// The level of the projection that gives the robust weights their start (before the level shift of
// long clips): 11 B-splines over 5 s, too coarse to follow a label swap of 0.2 s or more.
constexpr int kWeightLevel = 3;

}  // namespace

Reweighting::Reweighting(const kinematics::Model& model,
                         const Observations& observations,
                         const FitOptions& options,
                         const Eigen::MatrixXd& start_poses,
                         double tolerance_m)
    : model_(model),
      observations_(observations),
      options_(options),
      enabled_(AppliesLossByReweighting(options)),
      tolerance_m_(tolerance_m) {
  if (!enabled_) return;
  noise_m_ = EstimateMarkerNoise(observations);
  // The rigid start gives the floating base alone: its joints are at zero.
  Eigen::MatrixXd poses = Eigen::MatrixXd::Zero(start_poses.rows(), model.num_dofs());
  poses.leftCols(start_poses.cols()) = start_poses;
  ik_weights_ = RobustWeights(model,
                              observations,
                              ResidualNorms(model, observations, poses),
                              options.marker_loss,
                              noise_m_);
}

// The start basis follows a motion to within 0.08 s, and so it can follow labels swapped for half
// a second too, with the weights from the per-frame IK alone (robust, but a swap between markers
// of one body still bends it). The first weights come instead from the IK's poses projected onto
// the coarsest level, which cannot follow such a swap: there the swapped samples stand out. Where
// that basis misses fast movements, the frames are unresolved and the IK's weights hold (see
// Update). A Ceres solve at that level would not change the weights much: from the projection its
// Gauss-Newton steps overshoot, and most of a capped solve's iterations were rejected steps.
void Reweighting::Start(const basis::MultiresolutionBasis& basis,
                        const Eigen::MatrixXd& coefficients,
                        const std::vector<double>& frame_s,
                        const Eigen::MatrixXd& start_poses) {
  if (!enabled_) return;
  const int weight_level =
      std::min(kWeightLevel + LevelShift(observations_.duration()), basis.coarse_level());
  if (options_.method == Method::kWavelet && weight_level < basis.coarse_level()) {
    const basis::MultiresolutionBasis coarse(options_.basis.degree, weight_level, weight_level);
    Update(coarse, InitialCoefficients(model_, coarse, frame_s, start_poses));
  } else {
    Update(basis, coefficients);
  }
}

// In a frame the fit does not resolve yet (its median residual above the tolerance: a coarse
// early round misses fast movements by far more than the noise), a sample counts as an outlier
// only where the per-frame IK, robust itself and free of the basis' resolution, disagrees with it
// too. Where the fit resolves the frame, its own residuals decide, which also catches labels
// swapped for long enough that the per-frame IK followed them.
void Reweighting::Update(const basis::MultiresolutionBasis& basis,
                         const Eigen::MatrixXd& coefficients) {
  if (!enabled_) return;
  const Eigen::MatrixXd q = BasisTrajectory(basis,
                                            coefficients,
                                            model_.dof_names(),
                                            observations_.start_time(),
                                            observations_.duration())
                                .Evaluate(observations_.times, 0);
  const std::vector<double> norms = ResidualNorms(model_, observations_, q);
  std::vector<double> weights =
      RobustWeights(model_, observations_, norms, options_.marker_loss, noise_m_);
  std::vector<double> frame;
  for (int k = 0; k < observations_.num_frames(); ++k) {
    const int begin = observations_.frame_begin[k], end = observations_.frame_begin[k + 1];
    if (begin == end) continue;
    frame.assign(norms.begin() + begin, norms.begin() + end);
    std::nth_element(frame.begin(), frame.begin() + frame.size() / 2, frame.end());
    if (frame[frame.size() / 2] <= tolerance_m_) continue;
    for (int i = begin; i < end; ++i) weights[i] = std::max(weights[i], ik_weights_[i]);
  }
  ApplyWeights(observations_, weights, kInlierWeight, &weighted_, &inliers_);
}

}  // namespace wavefit::core::internal
