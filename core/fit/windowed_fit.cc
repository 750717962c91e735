#include "core/fit/windowed_fit.h"

#include "core/fit/frame_ik.h"
#include "core/fit/initial_guess.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>
#include <utility>

namespace wavefit::core {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string Seconds(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3g", value);
  return text;
}

}  // namespace

bool WindowOptions::IsValid(std::string* error) const {
  if (!(window_seconds >= 0) || !std::isfinite(window_seconds)) {
    *error = "window_seconds must be >= 0 (0: one window), got " + Seconds(window_seconds);
    return false;
  }
  if (window_seconds == 0) return true;
  if (window_seconds < 1) {
    *error = "window_seconds must be 0 or at least 1 s, got " + Seconds(window_seconds);
    return false;
  }
  if (!(overlap_seconds > 0) || !(overlap_seconds < window_seconds / 2)) {
    *error = "overlap_seconds must be > 0 and < window_seconds / 2 = " + Seconds(window_seconds / 2) +
             ", got " + Seconds(overlap_seconds);
    return false;
  }
  return true;
}

std::vector<std::pair<int, int>> PlanWindows(const Observations& observations, const WindowOptions& options) {
  const int frames = observations.num_frames();
  const double length = observations.duration();
  const double window = options.window_seconds, overlap = options.overlap_seconds;
  if (!(window > 0) || length <= window) return {{0, frames - 1}};
  // Equal windows no longer than `window`: each later one starts `step` after the last.
  const int n = static_cast<int>(std::ceil((length - overlap) / (window - overlap) - 1e-9));
  const double step = (length - overlap) / n;
  const std::vector<double>& times = observations.times;
  std::vector<std::pair<int, int>> plan;
  for (int i = 0; i < n; ++i) {
    const double a = observations.start_time() + i * step, b = a + step + overlap;
    int first = static_cast<int>(std::lower_bound(times.begin(), times.end(), a - 1e-9) - times.begin());
    int last = static_cast<int>(std::upper_bound(times.begin(), times.end(), b + 1e-9) - times.begin()) - 1;
    if (i == 0) first = 0;
    if (i == n - 1) last = frames - 1;
    plan.push_back({first, std::clamp(last, first, frames - 1)});
  }
  return plan;
}

Observations SliceObservations(const Observations& observations, int first, int last) {
  Observations slice;
  slice.rate = observations.rate;
  slice.num_model_markers = observations.num_model_markers;
  slice.times.assign(observations.times.begin() + first, observations.times.begin() + last + 1);
  const int begin = observations.frame_begin[first], end = observations.frame_begin[last + 1];
  slice.list.assign(observations.list.begin() + begin, observations.list.begin() + end);
  for (Observation& o : slice.list) o.frame -= first;
  slice.frame_begin.reserve(last - first + 2);
  for (int k = first; k <= last + 1; ++k) slice.frame_begin.push_back(observations.frame_begin[k] - begin);
  return slice;
}

bool FitTrajectoryWindowed(const kinematics::Model& model,
                           const Observations& observations,
                           const FitOptions& options,
                           const WindowOptions& window_options,
                           FitResult* result,
                           std::vector<WindowSummary>* windows,
                           std::string* error) {
  const auto start = Clock::now();
  *result = FitResult();
  windows->clear();
  if (!options.IsValid(error) || !window_options.IsValid(error)) return false;
  const std::vector<std::pair<int, int>> plan = PlanWindows(observations, window_options);
  // The sequential baseline solves frame by frame already: its memory does not grow with a
  // window's length.
  if (plan.size() == 1 || options.method == Method::kSequential) {
    return FitTrajectory(model, observations, options, result, error);
  }
  if (options.compute_jacobian) {
    *error = "compute_jacobian needs a single window (window_seconds = 0)";
    return false;
  }
  const int n = static_cast<int>(plan.size());
  const std::vector<double>& times = observations.times;
  for (int i = 0; i + 1 < n; ++i) {
    if (plan[i].second - plan[i + 1].first < 1) {
      *error = "the window overlap of " + Seconds(window_options.overlap_seconds) + " s holds fewer than 2 frames at " +
               Seconds(observations.rate) + " Hz";
      return false;
    }
  }
  FitOptions window = options;
  if (!(window.refinement.tolerance_m > 0)) window.refinement.tolerance_m = DefaultToleranceM(observations);
  // Each window's base rotation starts on the branch of the whole clip's rigid-fit unwrapping
  // at its first frame, the branch the previous window ends on. With no state passed from one
  // window to the next, the windows solve independently, `num_threads` at a time (each on one
  // thread: one window's Ceres solve gains little from more), with the same result whatever
  // the thread count.
  const Eigen::MatrixXd clip_base = InitialBasePoses(model, observations, options.base_rotation_reference);
  const int workers = std::max(1, std::min(options.solver.num_threads, n));
  if (workers > 1) window.solver.num_threads = 1;
  struct Part {
    bool done = false;
    bool ok = false;
    std::string error;
    FitResult result;
    double seconds = 0;
  };
  std::vector<Part> parts(n);
  auto solve_window = [&](int i) {
    const auto window_start = Clock::now();
    const auto [first, last] = plan[i];
    FitOptions own = window;
    if (i > 0 && clip_base.rows() > 0) own.base_rotation_reference = clip_base.block<1, 3>(first, 0).transpose();
    Part part;
    {
      const Observations slice = SliceObservations(observations, first, last);
      part.ok = FitTrajectory(model, slice, own, &part.result, &part.error);
    }
    if (!part.ok) {
      part.error = "window " + std::to_string(i + 1) + "/" + std::to_string(n) + " (" + Seconds(times[first]) + "-" +
                   Seconds(times[last]) + " s): " + part.error;
    }
    part.seconds = SecondsSince(window_start);
    part.done = true;
    return part;
  };
  std::mutex mutex;
  std::condition_variable finished;
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  auto work = [&]() {
    for (int i = next++; i < n && !failed; i = next++) {
      Part part = solve_window(i);
      if (!part.ok) failed = true;
      {
        std::lock_guard<std::mutex> lock(mutex);
        parts[i] = std::move(part);
      }
      finished.notify_all();
    }
  };
  std::vector<std::thread> threads;
  if (workers > 1) {
    for (int t = 0; t < workers; ++t) threads.emplace_back(work);
  }
  auto stop_workers = [&]() {
    failed = true;
    for (std::thread& thread : threads) thread.join();
    threads.clear();
  };
  std::vector<std::shared_ptr<const Trajectory>> trajectories;
  std::vector<std::pair<double, double>> blends;
  // The windows in time order, each as soon as it is solved (here on one thread).
  for (int i = 0; i < n; ++i) {
    Part part;
    if (workers == 1) {
      part = solve_window(i);
    } else {
      std::unique_lock<std::mutex> lock(mutex);
      finished.wait(lock, [&]() { return parts[i].done; });
      part = std::move(parts[i]);
    }
    if (!part.ok) {
      stop_workers();
      *error = part.error;
      return false;
    }
    const auto [first, last] = plan[i];
    if (i + 1 < n) blends.push_back({times[plan[i + 1].first], times[last]});
    WindowSummary summary;
    summary.index = i;
    summary.first_frame = first;
    summary.last_frame = last;
    summary.start_time = times[first];
    summary.end_time = times[last];
    summary.rounds = static_cast<int>(part.result.rounds.size());
    summary.iterations = part.result.iterations;
    summary.functions = part.result.rounds.empty() ? 0 : part.result.rounds.back().num_functions;
    summary.marker_rms_m = part.result.rounds.empty() ? 0 : part.result.rounds.back().marker_rms_m;
    summary.seconds = part.seconds;
    result->iterations += part.result.iterations;
    result->solver_seconds += part.result.solver_seconds;
    result->termination = part.result.termination;
    result->final_cost += part.result.final_cost;
    for (RoundSummary& round : part.result.rounds) result->rounds.push_back(std::move(round));
    windows->push_back(summary);
    trajectories.push_back(std::move(part.result.trajectory));
    if (window_options.on_window) {
      const double per_frame = SecondsSince(start) / (last + 1);
      window_options.on_window(summary, n, per_frame * (observations.num_frames() - 1 - last));
    }
  }
  stop_workers();
  result->trajectory =
      std::make_shared<const BlendedTrajectory>(std::move(trajectories), std::move(blends));
  result->tolerance_m = window.refinement.tolerance_m;
  result->underdetermined_frames = UnderdeterminedFrames(model, observations);
  result->total_seconds = SecondsSince(start);
  return true;
}

}  // namespace wavefit::core
