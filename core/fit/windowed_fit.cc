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

namespace {

// Each seam must hold two frames or more: the blend spans from the later window's first frame
// to the earlier window's last.
bool CheckOverlaps(const std::vector<std::pair<int, int>>& plan,
                   const Observations& observations,
                   const WindowOptions& window_options,
                   std::string* error) {
  for (size_t i = 0; i + 1 < plan.size(); ++i) {
    if (plan[i].second - plan[i + 1].first < 1) {
      *error = "the window overlap of " + Seconds(window_options.overlap_seconds) + " s holds fewer than 2 frames at " +
               Seconds(observations.rate) + " Hz";
      return false;
    }
  }
  return true;
}

// One window's fit and what it cost.
struct WindowFit {
  bool done = false;
  bool ok = false;
  std::string error;
  FitResult result;
  double seconds = 0;
};

// The fit of each window of `plan` on its own observations. Each window's base rotation starts
// on the branch of the whole clip's rigid-fit unwrapping at its first frame, the branch the
// previous window ends on. With no state passed from one window to the next, the windows solve
// independently, in any order and on any thread, with the same result.
class WindowSolver {
 public:
  WindowSolver(const kinematics::Model& model,
               const Observations& observations,
               const FitOptions& options,
               const std::vector<std::pair<int, int>>& plan,
               int threads_per_window)
      : model_(model),
        observations_(observations),
        plan_(plan),
        window_(options),
        clip_base_(InitialBasePoses(model, observations, options.base_rotation_reference)) {
    // Every window fits to the clip's tolerance.
    if (!(window_.refinement.tolerance_m > 0)) window_.refinement.tolerance_m = DefaultToleranceM(observations);
    window_.solver.num_threads = threads_per_window;
  }

  double tolerance_m() const { return window_.refinement.tolerance_m; }

  WindowFit Solve(int i) const {
    const auto window_start = Clock::now();
    const auto [first, last] = plan_[i];
    FitOptions own = window_;
    if (i > 0 && clip_base_.rows() > 0) own.base_rotation_reference = clip_base_.block<1, 3>(first, 0).transpose();
    WindowFit fit;
    {
      const Observations slice = SliceObservations(observations_, first, last);
      fit.ok = FitTrajectory(model_, slice, own, &fit.result, &fit.error);
    }
    if (!fit.ok) {
      const std::vector<double>& times = observations_.times;
      fit.error = "window " + std::to_string(i + 1) + "/" + std::to_string(plan_.size()) + " (" +
                  Seconds(times[first]) + "-" + Seconds(times[last]) + " s): " + fit.error;
    }
    fit.seconds = SecondsSince(window_start);
    fit.done = true;
    return fit;
  }

 private:
  const kinematics::Model& model_;
  const Observations& observations_;
  const std::vector<std::pair<int, int>>& plan_;
  FitOptions window_;
  const Eigen::MatrixXd clip_base_;
};

// Hands out the windows' fits in time order. With more than one worker, `workers` threads solve
// them ahead (each window on one thread: one window's Ceres solve gains little from more), and
// stop taking new windows once one has failed; with one, each is solved when asked for.
class WindowQueue {
 public:
  WindowQueue(const WindowSolver& solver, int n, int workers) : solver_(solver), n_(n), fits_(n) {
    if (workers == 1) return;
    for (int t = 0; t < workers; ++t) threads_.emplace_back([this]() { Work(); });
  }
  ~WindowQueue() { Stop(); }

  WindowFit Next(int i) {
    if (threads_.empty()) return solver_.Solve(i);
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, [&]() { return fits_[i].done; });
    return std::move(fits_[i]);
  }

  void Stop() {
    failed_ = true;
    for (std::thread& thread : threads_) thread.join();
    threads_.clear();
  }

 private:
  void Work() {
    for (int i = next_++; i < n_ && !failed_; i = next_++) {
      WindowFit fit = solver_.Solve(i);
      if (!fit.ok) failed_ = true;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        fits_[i] = std::move(fit);
      }
      finished_.notify_all();
    }
  }

  const WindowSolver& solver_;
  const int n_;
  std::vector<WindowFit> fits_;
  std::mutex mutex_;
  std::condition_variable finished_;
  std::atomic<int> next_{0};
  std::atomic<bool> failed_{false};
  std::vector<std::thread> threads_;
};

// Window i's summary, its fit's counts added to `result`.
WindowSummary AddWindow(const Observations& observations,
                        const std::pair<int, int>& frames,
                        int i,
                        WindowFit* fit,
                        FitResult* result) {
  const auto [first, last] = frames;
  const std::vector<double>& times = observations.times;
  WindowSummary summary;
  summary.index = i;
  summary.first_frame = first;
  summary.last_frame = last;
  summary.start_time = times[first];
  summary.end_time = times[last];
  summary.rounds = static_cast<int>(fit->result.rounds.size());
  summary.iterations = fit->result.iterations;
  summary.functions = fit->result.rounds.empty() ? 0 : fit->result.rounds.back().num_functions;
  summary.marker_rms_m = fit->result.rounds.empty() ? 0 : fit->result.rounds.back().marker_rms_m;
  summary.seconds = fit->seconds;
  result->iterations += fit->result.iterations;
  result->solver_seconds += fit->result.solver_seconds;
  result->termination = fit->result.termination;
  result->final_cost += fit->result.final_cost;
  for (RoundSummary& round : fit->result.rounds) result->rounds.push_back(std::move(round));
  return summary;
}

}  // namespace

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
  if (!CheckOverlaps(plan, observations, window_options, error)) return false;
  const int n = static_cast<int>(plan.size());
  const int workers = std::max(1, std::min(options.solver.num_threads, n));
  const WindowSolver solver(model, observations, options, plan, workers > 1 ? 1 : options.solver.num_threads);
  WindowQueue queue(solver, n, workers);
  std::vector<std::shared_ptr<const Trajectory>> trajectories;
  std::vector<std::pair<double, double>> blends;
  // The windows in time order, each as soon as it is solved.
  for (int i = 0; i < n; ++i) {
    WindowFit fit = queue.Next(i);
    if (!fit.ok) {
      *error = fit.error;
      return false;
    }
    const int last = plan[i].second;
    if (i + 1 < n) blends.push_back({observations.times[plan[i + 1].first], observations.times[last]});
    windows->push_back(AddWindow(observations, plan[i], i, &fit, result));
    trajectories.push_back(std::move(fit.result.trajectory));
    if (window_options.on_window) {
      const double per_frame = SecondsSince(start) / (last + 1);
      window_options.on_window(windows->back(), n, per_frame * (observations.num_frames() - 1 - last));
    }
  }
  queue.Stop();
  result->trajectory =
      std::make_shared<const BlendedTrajectory>(std::move(trajectories), std::move(blends));
  result->tolerance_m = solver.tolerance_m();
  result->underdetermined_frames = UnderdeterminedFrames(model, observations);
  result->total_seconds = SecondsSince(start);
  return true;
}

}  // namespace wavefit::core
