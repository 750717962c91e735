// Whole fits of synthetic clips with the shipped performer (38 DOF, 41 CMU markers): 5, 20 and
// 60 s at 60 and 120 Hz, each method, with wavefit's defaults (FitOptions()). The clip: smooth
// random motion up to 1 Hz, one fast movement per 5 s, 1 mm noise, occlusion gaps (about 4 %
// missing), seed 21. Counters: mocap frames per second of wall time, peak resident memory of the
// process (run one case per process, as tools/bench/bench.sh does, for a per-case peak), and accuracy
// against the truth (joint RMS in degrees, marker RMS in mm) and smoothness (RMS jerk).
//
// Names: fit/<method>/<seconds>s/<rate>Hz, fitted as `wavefit fit` does (windows of 5 s with
// 1 s overlap for longer clips); fit/wavelet-refined-start/... with refinement on the initial
// guess (configs/fast.flags); fit/wavelet-one-window/... as one window (--window_seconds=0).
// The B-spline baseline uses the level whose knots are about 1/8 s apart over the clip (or the
// window), the resolution the adaptive method reaches on this motion.

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/fit/fit.h"
#include "core/fit/fit_errors.h"
#include "core/fit/model_files.h"
#include "core/fit/windowed_fit.h"
#include "core/io/marker_matching.h"
#include "core/pipeline/fit_report.h"
#include "core/synth/synth.h"
#include "kinematics/urdf_loader.h"

namespace wavefit {
namespace {

kinematics::Model Performer() {
  kinematics::Model model;
  std::string error;
  const std::string root = WAVEFIT_SOURCE_DIR;
  if (!kinematics::LoadUrdf(root + "/configs/models/performer.urdf", &model, &error) ||
      !core::LoadMarkerSet(root + "/configs/markersets/performer_cmu41.csv", &model, &error)) {
    std::fprintf(stderr, "bench_fit: %s\n", error.c_str());
    std::exit(1);
  }
  return model;
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // kB on Linux
}

void BM_Fit(benchmark::State& state, core::Method method, double seconds, double rate, double window_seconds,
            bool refine_initial_guess) {
  const kinematics::Model model = Performer();
  core::SynthOptions synth;
  synth.duration_s = seconds;
  synth.rate_hz = rate;
  synth.noise_mm = 1;
  synth.occlusion_rate = 0.2;
  synth.fast_movements = std::max(1, static_cast<int>(seconds / 5));
  synth.seed = 21;
  core::SynthCapture capture;
  std::string error;
  if (!core::SynthesizeCapture(model, synth, &capture, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  std::vector<std::string> names;
  for (const auto& marker : model.markers()) names.push_back(marker.name);
  io::MarkerMatch match;
  core::Observations observations;
  if (!io::MatchMarkers(capture.markers, names, {}, &match, &error) ||
      !core::MakeObservations(model, capture.markers, match, &observations, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  core::FitOptions options;
  options.method = method;
  options.refinement.refine_initial_guess = refine_initial_guess;
  const double span = window_seconds > 0 ? std::min(seconds, window_seconds) : seconds;
  options.basis.bspline_level = std::max(3, static_cast<int>(std::ceil(std::log2(8 * span))));
  core::WindowOptions window_options;  // `wavefit fit`'s defaults: 5 s windows, 1 s overlap
  window_options.window_seconds = window_seconds;
  core::FitResult result;
  std::vector<core::WindowSummary> windows;
  double wall = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    if (!core::FitTrajectoryWindowed(model, observations, options, window_options, &result, &windows, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const int frames = observations.num_frames();
  const Eigen::MatrixXd q = result.trajectory->Evaluate(capture.times, 0);
  const Eigen::MatrixXd joint_error = (q - capture.truth).rightCols(q.cols() - 6);
  const core::FitErrors errors = core::ComputeFitErrors(model, observations, *result.trajectory);
  state.counters["frames"] = frames;
  state.counters["frames_per_s"] = frames / wall;
  state.counters["peak_rss_mb"] = PeakRssMb();
  state.counters["joint_rms_deg"] = std::sqrt(joint_error.squaredNorm() / joint_error.size()) * 180 / M_PI;
  state.counters["marker_rms_mm"] = errors.marker_rms_m * 1e3;
  state.counters["rms_jerk"] = core::RmsJerk(*result.trajectory, rate);
  state.counters["iterations"] = result.iterations;
  state.counters["rounds"] = static_cast<double>(result.rounds.size());
  state.counters["windows"] = static_cast<double>(std::max<size_t>(1, windows.size()));
}

}  // namespace
}  // namespace wavefit

int main(int argc, char** argv) {
  using wavefit::core::Method;
  auto add = [](const std::string& name, Method method, double seconds, double rate, double window_seconds,
                bool refine) {
    benchmark::RegisterBenchmark(name.c_str(), wavefit::BM_Fit, method, seconds, rate, window_seconds, refine)
        ->Iterations(1)
        ->Unit(benchmark::kSecond)
        ->UseRealTime();
  };
  const double kDefaultWindow = wavefit::core::WindowOptions().window_seconds;
  for (Method method : {Method::kWavelet, Method::kBSpline, Method::kSequential}) {
    for (double seconds : {5.0, 20.0, 60.0}) {
      for (double rate : {60.0, 120.0}) {
        const std::string clip = std::to_string(static_cast<int>(seconds)) + "s/" +
                                 std::to_string(static_cast<int>(rate)) + "Hz";
        add("fit/" + wavefit::core::MethodName(method) + "/" + clip, method, seconds, rate, kDefaultWindow, false);
        if (method == Method::kWavelet) {
          // The faster start (FitOptions::refine_initial_guess, configs/fast.flags).
          add("fit/wavelet-refined-start/" + clip, method, seconds, rate, kDefaultWindow, true);
          // One window over the whole clip (--window_seconds=0): what windows save.
          if (seconds > kDefaultWindow && seconds <= 20) add("fit/wavelet-one-window/" + clip, method, seconds, rate, 0, false);
        }
      }
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
