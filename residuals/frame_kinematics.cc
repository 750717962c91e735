#include "residuals/frame_kinematics.h"

#include <algorithm>
#include <thread>

#include "kinematics/forward_kinematics.h"

namespace wavefit::residuals {

FrameKinematics::FrameKinematics(const kinematics::Model* model,
                                 const CoefficientLayout* layout,
                                 std::vector<FrameBasis> frames,
                                 int num_threads)
    : model_(model),
      layout_(layout),
      frames_(std::move(frames)),
      num_threads_(std::max(1, num_threads)),
      q_(frames_.size(), Eigen::VectorXd::Zero(model->num_dofs())),
      data_(frames_.size(), kinematics::ModelData(*model)) {}

void FrameKinematics::PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) {
  // A Jacobian request at the point whose residuals were just evaluated needs only the
  // Jacobians; everything else recomputes from the new point.
  if (!new_evaluation_point && (have_jacobians_ || !evaluate_jacobians)) return;
  Update(evaluate_jacobians);
}

void FrameKinematics::Update(bool evaluate_jacobians) {
  const int n = num_frames();
  const int threads = std::min(num_threads_, std::max(1, n / 16));
  if (threads <= 1) {
    UpdateRange(0, n, evaluate_jacobians);
  } else {
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t) {
      const int begin = n * t / threads, end = n * (t + 1) / threads;
      workers.emplace_back([this, begin, end, evaluate_jacobians] {
        UpdateRange(begin, end, evaluate_jacobians);
      });
    }
    for (auto& worker : workers) worker.join();
  }
  have_jacobians_ = evaluate_jacobians;
}

void FrameKinematics::UpdateRange(int begin, int end, bool evaluate_jacobians) {
  for (int k = begin; k < end; ++k) {
    layout_->Combine(frames_[k].functions, frames_[k].values, &q_[k]);
    kinematics::ForwardKinematics(*model_, q_[k], &data_[k]);
    if (evaluate_jacobians) kinematics::MarkerJacobians(*model_, q_[k], &data_[k]);
  }
}

}  // namespace wavefit::residuals
