// Forward kinematics and marker Jacobians per mocap frame, for the shipped performer (38 DOF,
// 41 markers) and the Unitree G1 with its CMU marker set, at random configurations.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "core/fit/model_files.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/urdf_loader.h"

namespace wavefit::kinematics {
namespace {

Model Load(const std::string& urdf, const std::string& markerset) {
  Model model;
  std::string error;
  const std::string root = WAVEFIT_SOURCE_DIR;
  if (!LoadUrdf(root + "/" + urdf, &model, &error) ||
      !core::LoadMarkerSet(root + "/" + markerset, &model, &error)) {
    std::fprintf(stderr, "bench_kinematics: %s\n", error.c_str());
    std::exit(1);
  }
  return model;
}

std::vector<Eigen::VectorXd> RandomStates(const Model& model) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  std::vector<Eigen::VectorXd> states(256, Eigen::VectorXd(model.num_dofs()));
  for (auto& q : states) {
    for (int i = 0; i < q.size(); ++i) q[i] = uniform(rng);
  }
  return states;
}

void Run(benchmark::State& state, const Model& model, bool jacobians) {
  ModelData data(model);
  const std::vector<Eigen::VectorXd> states = RandomStates(model);
  size_t i = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& q = states[i++ % states.size()];
    ForwardKinematics(model, q, &data);
    if (jacobians) MarkerJacobians(model, q, &data);
    benchmark::DoNotOptimize(data.p_WM.data());
  }
  state.counters["dofs"] = model.num_dofs();
  state.counters["markers"] = model.num_markers();
  state.SetItemsProcessed(state.iterations());
}

const Model& Performer() {
  static const Model model = Load("configs/models/performer.urdf", "configs/markersets/performer_cmu41.csv");
  return model;
}
const Model& G1() {
  static const Model model =
      Load("configs/robots/unitree_g1/g1_29dof.urdf", "configs/markersets/g1_cmu41.csv");
  return model;
}

void BM_PerformerForwardKinematics(benchmark::State& state) { Run(state, Performer(), false); }
void BM_PerformerMarkerJacobians(benchmark::State& state) { Run(state, Performer(), true); }
void BM_G1ForwardKinematics(benchmark::State& state) { Run(state, G1(), false); }
void BM_G1MarkerJacobians(benchmark::State& state) { Run(state, G1(), true); }

BENCHMARK(BM_PerformerForwardKinematics);
BENCHMARK(BM_PerformerMarkerJacobians);
BENCHMARK(BM_G1ForwardKinematics);
BENCHMARK(BM_G1MarkerJacobians);

}  // namespace
}  // namespace wavefit::kinematics

BENCHMARK_MAIN();
