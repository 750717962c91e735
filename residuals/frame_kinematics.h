#pragma once

#include <ceres/evaluation_callback.h>

#include <Eigen/Core>
#include <vector>

#include "kinematics/model.h"
#include "residuals/coefficient_layout.h"

namespace wavefit::residuals {

/// The basis functions that are nonzero at one frame time and their values there.
struct FrameBasis {
  std::vector<int> functions;  ///< Indices of active basis functions (rows of the layout).
  std::vector<double> values;  ///< phi_a(t_k), same order.
};

/// Forward kinematics of every frame, computed once per evaluation point and shared by all the
/// marker residuals of that frame (paper eq. 1 at f(t_k)). Registered with the ceres::Problem
/// as its EvaluationCallback: Ceres copies the new point into the layout's storage and calls
/// PrepareForEvaluation before any MarkerResidual::Evaluate, which then only reads the cache.
/// Frames are processed in parallel by `num_threads` threads, each with its own ModelData.
class FrameKinematics : public ceres::EvaluationCallback {
 public:
  FrameKinematics(const kinematics::Model* model,
                  const CoefficientLayout* layout,
                  std::vector<FrameBasis> frames,
                  int num_threads);

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;

  /// Recomputes q, marker positions (and Jacobians) of every frame from the layout's storage.
  void Update(bool evaluate_jacobians);

  int num_frames() const { return static_cast<int>(frames_.size()); }
  int num_threads() const { return num_threads_; }
  const FrameBasis& basis(int frame) const { return frames_[frame]; }
  const Eigen::VectorXd& q(int frame) const { return q_[frame]; }
  const kinematics::ModelData& data(int frame) const { return data_[frame]; }
  const kinematics::Model& model() const { return *model_; }
  const CoefficientLayout& layout() const { return *layout_; }

 private:
  void UpdateRange(int begin, int end, bool evaluate_jacobians);

  const kinematics::Model* model_;
  const CoefficientLayout* layout_;
  std::vector<FrameBasis> frames_;
  int num_threads_;
  std::vector<Eigen::VectorXd> q_;
  std::vector<kinematics::ModelData> data_;
  bool have_jacobians_ = false;
};

}  // namespace wavefit::residuals
