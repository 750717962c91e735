// A residual term of the application's own, used through wavefit's public API only: a weak
// pull of every joint towards a rest pose, e_k = sqrt(w) (q_j(t_k) - rest_j) at each frame,
// then the bundled clip fitted with it.
//   custom_term CLIP.c3d MODEL.urdf MARKERSET.csv [WEIGHT]

#include <ceres/cost_function.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "core/fit/fit.h"
#include "core/fit/fit_errors.h"
#include "core/fit/load_observations.h"
#include "core/fit/model_files.h"

namespace {

using wavefit::residuals::FrameBasis;

struct RestPoseOptions {
  double weight = 1e-4;  // per frame and joint, relative to marker residuals in metres
};

// One frame's joints of one kinematic chain: q(t_k) = sum_a phi_a(t_k) c_a over its blocks.
class RestPoseResidual : public ceres::CostFunction {
 public:
  RestPoseResidual(const FrameBasis& basis, int width, double weight)
      : values_(basis.values), width_(width), sqrt_weight_(std::sqrt(weight)) {
    set_num_residuals(width);
    for (size_t a = 0; a < values_.size(); ++a) mutable_parameter_block_sizes()->push_back(width);
  }
  bool Evaluate(double const* const* c, double* residuals, double** jacobians) const override {
    for (int p = 0; p < width_; ++p) {
      residuals[p] = 0;
      for (size_t a = 0; a < values_.size(); ++a) residuals[p] += sqrt_weight_ * values_[a] * c[a][p];
    }
    for (size_t a = 0; jacobians != nullptr && a < values_.size(); ++a) {
      if (jacobians[a] == nullptr) continue;
      for (int i = 0; i < width_ * width_; ++i) jacobians[a][i] = 0;
      for (int p = 0; p < width_; ++p) jacobians[a][p * width_ + p] = sqrt_weight_ * values_[a];
    }
    return true;
  }

 private:
  std::vector<double> values_;
  int width_;
  double sqrt_weight_;
};

// The term: one residual per frame and joint chain (chain 0, the floating base, is left free).
class RestPoseTerm : public wavefit::residuals::ResidualTerm {
 public:
  explicit RestPoseTerm(const RestPoseOptions& options) : options_(options) {}
  std::string name() const override { return "rest_pose"; }
  int AddTo(const wavefit::residuals::TermContext& context) const override {
    int added = 0;
    std::vector<double*> blocks;
    for (int k = 0; k < context.kinematics->num_frames(); ++k) {
      const FrameBasis& basis = context.kinematics->basis(k);
      for (int c = 1; c < context.layout->num_chains(); ++c) {
        blocks.clear();
        for (int function : basis.functions) blocks.push_back(context.layout->block(function, c));
        auto* cost = new RestPoseResidual(basis, context.layout->chain_size(c), options_.weight);
        context.problem->AddResidualBlock(cost, nullptr, blocks);
        ++added;
      }
    }
    return added;
  }

 private:
  RestPoseOptions options_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s CLIP.c3d MODEL.urdf MARKERSET.csv [WEIGHT]\n", argv[0]);
    return 2;
  }
  wavefit::core::ModelFiles files;
  files.urdf = argv[2];
  files.markerset = argv[3];
  wavefit::kinematics::Model model;
  std::string error;
  if (!wavefit::core::LoadModel(files, &model, nullptr, &error)) {
    std::fprintf(stderr, "custom_term: error: %s\n", error.c_str());
    return 1;
  }
  wavefit::core::ObservationLoadOptions load;
  load.end = 3.0;  // the first 3 s, as the demo
  wavefit::core::Observations observations;
  if (!wavefit::core::LoadObservations(argv[1], load, model, &observations, nullptr, &error)) {
    std::fprintf(stderr, "custom_term: error: %s\n", error.c_str());
    return 1;
  }
  RestPoseOptions rest;
  if (argc > 4) rest.weight = std::atof(argv[4]);
  wavefit::core::FitOptions options;
  options.terms.push_back(std::make_shared<RestPoseTerm>(rest));
  wavefit::core::FitResult result;
  if (!wavefit::core::FitTrajectory(model, observations, options, &result, &error)) {
    std::fprintf(stderr, "custom_term: error: %s\n", error.c_str());
    return 1;
  }
  const wavefit::core::FitErrors errors = wavefit::core::ComputeFitErrors(model, observations, *result.trajectory);
  std::printf("rest_pose weight %g: %d frames, %zu rounds, marker RMS %.2f mm\n", rest.weight,
              observations.num_frames(), result.rounds.size(), errors.marker_rms_m * 1e3);
  return 0;
}
