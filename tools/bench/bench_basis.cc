// Basis evaluation per sample (MultiresolutionBasis::EvaluateNonzero): the cost of one frame's
// basis row, cubic, coarse level 3, for the coarse B-splines alone, every wavelet up to level K
// active, and the same set lifted to the B-splines of V^K (basis/lifting.h).

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "basis/lifting.h"
#include "basis/multiresolution_basis.h"

namespace wavefit::basis {
namespace {

std::vector<double> RandomTimes() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uniform(0, 1);
  std::vector<double> times(4096);
  for (double& t : times) t = uniform(rng);
  return times;
}

void Run(benchmark::State& state, const MultiresolutionBasis& basis, int derivative) {
  const std::vector<double> times = RandomTimes();
  std::vector<int> functions;
  std::vector<double> values;
  size_t i = 0, nonzero = 0;
  for (auto _ : state) {
    basis.EvaluateNonzero(times[i++ % times.size()], derivative, &functions, &values);
    nonzero += functions.size();
    benchmark::DoNotOptimize(values.data());
  }
  state.counters["nonzero"] = static_cast<double>(nonzero) / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
}

void BM_BasisCoarseOnly(benchmark::State& state) {
  Run(state, MultiresolutionBasis(3, 3, static_cast<int>(state.range(0))), 0);
}

void BM_BasisAllWavelets(benchmark::State& state) {
  MultiresolutionBasis basis(3, 3, static_cast<int>(state.range(0)));
  for (int level = 3; level < basis.max_level(); ++level) basis.AddLevel(level);
  Run(state, basis, static_cast<int>(state.range(1)));
}

void BM_BasisLifted(benchmark::State& state) {
  MultiresolutionBasis basis(3, 3, static_cast<int>(state.range(0)));
  for (int level = 3; level < basis.max_level(); ++level) basis.AddLevel(level);
  Run(state, LiftedBasis(basis).basis(), 0);
}

BENCHMARK(BM_BasisCoarseOnly)->Arg(8);
BENCHMARK(BM_BasisAllWavelets)->ArgsProduct({{8, 12}, {0, 3}});
BENCHMARK(BM_BasisLifted)->Arg(8)->Arg(12);

}  // namespace
}  // namespace wavefit::basis

BENCHMARK_MAIN();
