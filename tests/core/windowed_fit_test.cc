#include "core/fit/windowed_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/synth/synth.h"
#include "kinematics/marker_set.h"
#include "kinematics/urdf_loader.h"
#include "tests/core/fit_test_support.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

using testing::DefaultTerms;
using testing::ObservationsOf;
using testing::Performer;
using testing::SourcePath;

// Frames at `rate` over `seconds`, each with observations of markers 0 and 1.
Observations Uniform(double seconds, double rate) {
  Observations observations;
  observations.rate = rate;
  observations.num_model_markers = 2;
  const int frames = static_cast<int>(std::floor(seconds * rate + 1e-9)) + 1;
  for (int k = 0; k < frames; ++k) {
    observations.times.push_back(0.25 + k / rate);
    observations.frame_begin.push_back(static_cast<int>(observations.list.size()));
    for (int j = 0; j < 2; ++j) observations.list.push_back({k, j, Eigen::Vector3d(k, j, 0)});
  }
  observations.frame_begin.push_back(static_cast<int>(observations.list.size()));
  return observations;
}

TEST(WindowOptions, RejectsNegativeTinyAndOverlongOverlaps) {
  std::string error;
  WindowOptions options;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  for (const auto& [window, overlap] : std::vector<std::pair<double, double>>{
           {-1, 1}, {0.5, 0.1}, {10, 5}, {10, 7}, {10, 0}, {10, -1}, {std::nan(""), 1}, {10, std::nan("")}}) {
    options.window_seconds = window;
    options.overlap_seconds = overlap;
    error.clear();
    EXPECT_FALSE(options.IsValid(&error)) << window << " " << overlap;
    // The message names the field.
    EXPECT_TRUE(error.rfind("window_seconds", 0) == 0 || error.rfind("overlap_seconds", 0) == 0) << error;
  }
  options.window_seconds = 0;  // one window: the overlap does not matter
  options.overlap_seconds = 100;
  EXPECT_TRUE(options.IsValid(&error)) << error;
}

TEST(PlanWindows, EqualOverlappingWindowsCoverTheClip) {
  const Observations observations = Uniform(12, 30);
  WindowOptions options;
  options.window_seconds = 5;
  options.overlap_seconds = 1;
  const auto plan = PlanWindows(observations, options);
  ASSERT_EQ(plan.size(), 3u);  // ceil((12 - 1) / (5 - 1))
  EXPECT_EQ(plan.front().first, 0);
  EXPECT_EQ(plan.back().second, observations.num_frames() - 1);
  const auto& t = observations.times;
  for (size_t i = 0; i < plan.size(); ++i) {
    EXPECT_LE(t[plan[i].second] - t[plan[i].first], 5.0 + 1e-9) << i;
    EXPECT_NEAR(t[plan[i].second] - t[plan[i].first], 11.0 / 3 + 1, 1.0 / 30 + 1e-9) << i;
    if (i + 1 < plan.size()) {
      EXPECT_NEAR(t[plan[i].second] - t[plan[i + 1].first], 1.0, 1.0 / 30 + 1e-9) << i;
      // Seams do not overlap each other.
      if (i + 2 < plan.size()) {
        EXPECT_LT(plan[i].second, plan[i + 2].first);
      }
    }
  }
  options.window_seconds = 12;  // as long as the clip: one window
  EXPECT_EQ(PlanWindows(observations, options).size(), 1u);
  options.window_seconds = 0;
  EXPECT_EQ(PlanWindows(observations, options).size(), 1u);
}

TEST(SliceObservations, RenumbersFramesAndKeepsTheirObservations) {
  const Observations observations = Uniform(2, 10);
  const Observations slice = SliceObservations(observations, 5, 12);
  ASSERT_EQ(slice.num_frames(), 8);
  EXPECT_DOUBLE_EQ(slice.start_time(), observations.times[5]);
  EXPECT_EQ(slice.frame_begin.front(), 0);
  EXPECT_EQ(slice.frame_begin.back(), static_cast<int>(slice.list.size()));
  ASSERT_EQ(slice.list.size(), 16u);
  for (int k = 0; k < slice.num_frames(); ++k) {
    for (int i = slice.frame_begin[k]; i < slice.frame_begin[k + 1]; ++i) {
      EXPECT_EQ(slice.list[i].frame, k);
      EXPECT_DOUBLE_EQ(slice.list[i].y_W.x(), k + 5);  // the original frame's measurement
    }
  }
}

// Largest and RMS |difference| over the angle DOFs (base rotation vector and joints), degrees.
struct AngleDifference {
  double max_deg = 0, rms_deg = 0;
};
AngleDifference AngleDifferenceDeg(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::vector<int>& rows) {
  AngleDifference difference;
  int count = 0;
  for (int row : rows) {
    for (int dof = 0; dof < a.cols(); ++dof) {
      if (dof >= 3 && dof < 6) continue;  // base translation, metres
      const double deg = std::abs(a(row, dof) - b(row, dof)) * 180 / M_PI;
      difference.max_deg = std::max(difference.max_deg, deg);
      difference.rms_deg += deg * deg;
      ++count;
    }
  }
  difference.rms_deg = count > 0 ? std::sqrt(difference.rms_deg / count) : 0;
  return difference;
}

struct Comparison {
  double clip_seconds = 6, rate_hz = 15, window_seconds = 2.6, overlap_seconds = 0.8;
  int windows = 3;
  int single_max_level = 8;  ///< Of the one-window fit (longer clips need more levels).
};

// Fits a noiseless, complete synthetic clip windowed and as one window with the same options
// (and the default plug-ins) and checks that they agree, and that the windowed trajectory's
// velocity and acceleration do not jump at the ends of each blend. The tolerance is tight so
// that both fits are accurate and their difference is the windowing's. (With the default
// tolerance, 0.05 mm on noiseless data, the adaptive loop stopped each 3.3 s window of an 8 s
// clip at 40-90 um of marker RMS, the one window at 18 um, and the two differed by up to
// 0.5 deg in weakly observed shoulder rotation.)
void CompareWindowedWithOneWindow(const Comparison& c) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = c.clip_seconds;
  synth.rate_hz = c.rate_hz;
  synth.seed = 21;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  FitOptions options;
  options.terms = DefaultTerms();
  options.prior.lambda = 1e-14;
  options.refinement.tolerance_m = 0.02e-3;
  options.refinement.coefficient_threshold = 1e-4;
  WindowOptions windows;
  windows.window_seconds = c.window_seconds;
  windows.overlap_seconds = c.overlap_seconds;
  int reported = 0;
  windows.on_window = [&reported, &c](const WindowSummary& window, int n, double seconds_left) {
    EXPECT_EQ(window.index, reported++);
    EXPECT_EQ(n, c.windows) << "windows";
    EXPECT_GE(seconds_left, 0);
  };
  FitResult windowed, single;
  std::vector<WindowSummary> summaries;
  ASSERT_TRUE(FitTrajectoryWindowed(model, observations, options, windows, &windowed, &summaries, &error)) << error;
  FitOptions one = options;
  one.basis.max_level = c.single_max_level;
  ASSERT_TRUE(FitTrajectory(model, observations, one, &single, &error)) << error;
  const auto* blended = dynamic_cast<const BlendedTrajectory*>(windowed.trajectory.get());
  ASSERT_NE(blended, nullptr);
  ASSERT_EQ(summaries.size(), static_cast<size_t>(c.windows));
  EXPECT_EQ(reported, c.windows);
  EXPECT_NEAR(windowed.tolerance_m, single.tolerance_m, 1e-12) << "one tolerance for every window";

  const auto& blends = blended->blends();
  ASSERT_EQ(blends.size(), static_cast<size_t>(c.windows - 1));
  std::vector<int> at_seams, away;
  for (int k = 0; k < observations.num_frames(); ++k) {
    const double t = observations.times[k];
    const bool in_seam = std::any_of(blends.begin(), blends.end(),
                                     [t](const auto& b) { return t >= b.first && t <= b.second; });
    (in_seam ? at_seams : away).push_back(k);
  }
  const Eigen::MatrixXd q_windowed = windowed.trajectory->Evaluate(observations.times, 0);
  const Eigen::MatrixXd q_single = single.trajectory->Evaluate(observations.times, 0);
  const AngleDifference away_deg = AngleDifferenceDeg(q_windowed, q_single, away);
  const AngleDifference seam_deg = AngleDifferenceDeg(q_windowed, q_single, at_seams);
  const AngleDifference single_truth = AngleDifferenceDeg(q_single, capture.truth, away);
  const AngleDifference windowed_truth = AngleDifferenceDeg(q_windowed, capture.truth, away);
  std::printf("windowed vs one window: away from seams max %.3f rms %.3f deg, at seams max %.3f rms %.3f deg; "
              "vs truth: one window max %.3f rms %.3f, windowed max %.3f rms %.3f deg\n",
              away_deg.max_deg, away_deg.rms_deg, seam_deg.max_deg, seam_deg.rms_deg, single_truth.max_deg,
              single_truth.rms_deg, windowed_truth.max_deg, windowed_truth.rms_deg);
  EXPECT_LT(away_deg.max_deg, 0.1);
  EXPECT_LT(seam_deg.max_deg, 0.3);

  // No jump in q' or q'' at either end of each blend, though the windows themselves differ there.
  const double h = 1e-7;
  double worst_jump[3] = {0, 0, 0}, worst_switch[3] = {0, 0, 0};
  for (size_t w = 0; w < blends.size(); ++w) {
    for (double seam : {blends[w].first, blends[w].second}) {
      for (int d = 1; d <= 2; ++d) {
        const Eigen::MatrixXd sides = windowed.trajectory->Evaluate({seam - h, seam + h}, d);
        const double jump = (sides.row(1) - sides.row(0)).cwiseAbs().maxCoeff();
        const double switch_jump = (blended->windows()[w + 1]->Evaluate({seam}, d) -
                                    blended->windows()[w]->Evaluate({seam}, d))
                                       .cwiseAbs()
                                       .maxCoeff();
        worst_jump[d] = std::max(worst_jump[d], jump);
        worst_switch[d] = std::max(worst_switch[d], switch_jump);
        EXPECT_LT(jump, d == 1 ? 1e-4 : 1e-3) << seam << " " << d;
        EXPECT_GT(switch_jump, 10 * jump) << "the check would not see a switch at " << seam;
      }
    }
  }
  std::printf("largest jump across a blend end (h = 1e-7 s): velocity %.2e rad/s (a plain switch: %.2e), "
              "acceleration %.2e rad/s^2 (a plain switch: %.2e)\n",
              worst_jump[1], worst_switch[1], worst_jump[2], worst_switch[2]);
}

// 6 s at 15 Hz in 2.6 s windows with 0.8 s overlap: 3 windows of 2.53 s, 2 seams (~15 s).
TEST(FitTrajectoryWindowed, AgreesWithOneWindowAndHasNoJumpsAtSeams) { CompareWindowedWithOneWindow({}); }

// Windows solved two at a time give the very fit of one at a time, reported in time order.
TEST(FitTrajectoryWindowed, ParallelWindowsGiveTheSameFitInOrder) {
  const kinematics::Model model = Performer();
  SynthOptions synth;
  synth.duration_s = 6;
  synth.rate_hz = 15;
  synth.noise_mm = 1;
  synth.seed = 21;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  const Observations observations = ObservationsOf(model, capture.markers);
  WindowOptions windows;
  windows.window_seconds = 2.6;
  windows.overlap_seconds = 0.8;
  std::vector<int> order;
  windows.on_window = [&order](const WindowSummary& window, int, double) { order.push_back(window.index); };
  FitResult results[2];
  for (int threads : {1, 2}) {
    FitOptions options;
    options.terms = DefaultTerms();
    options.solver.num_threads = threads;
    std::vector<WindowSummary> summaries;
    order.clear();
    ASSERT_TRUE(FitTrajectoryWindowed(model, observations, options, windows, &results[threads - 1], &summaries,
                                      &error))
        << error;
    EXPECT_EQ(order, (std::vector<int>{0, 1, 2})) << threads << " threads";
  }
  EXPECT_EQ(results[0].iterations, results[1].iterations);
  const Eigen::MatrixXd a = results[0].trajectory->Evaluate(observations.times, 0);
  const Eigen::MatrixXd b = results[1].trajectory->Evaluate(observations.times, 0);
  EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
}

// A long clip: 60 s at 30 Hz in 10 s windows with 1 s overlap (7 windows of 9.43 s);
// the one window gets 3 more levels (its finest wavelets as fine as the windows'). Tens of
// minutes in Release: run with --gtest_also_run_disabled_tests.
TEST(FitTrajectoryWindowed, DISABLED_SixtySecondClipAgreesWithOneWindow) {
  Comparison c;
  c.clip_seconds = 60;
  c.rate_hz = 30;
  c.window_seconds = 10;
  c.overlap_seconds = 1;
  c.windows = 7;
  c.single_max_level = 11;
  CompareWindowedWithOneWindow(c);
}

}  // namespace
}  // namespace wavefit::core
