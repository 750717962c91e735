#include "core/synth/synth.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <utility>

#include "core/fit/trajectory.h"
#include "core/io/atomic_file.h"
#include "core/io/trc.h"
#include "core/synth/internal/synth_corruption.h"
#include "core/synth/internal/synth_random.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/limbs.h"

namespace wavefit::core {
namespace {

using Json = nlohmann::ordered_json;
using internal::Random;
using internal::kMotion;

constexpr double kPi = internal::kSynthPi;
constexpr double kDeg = kPi / 180.0;
constexpr int kSinusoids = 5;
constexpr double kFastHeight = 0.8;     // rad
constexpr double kPelvisHeight = 0.93;  // m
constexpr double kYawLimit = 60 * kDeg, kYawAmplitude = 30 * kDeg;
constexpr double kTiltLimit = 10 * kDeg, kTiltAmplitude = 5 * kDeg;
constexpr double kSway = 0.2, kHeightSway = 0.02, kMaxWalkSpeed = 0.5;  // m, m, m/s
// The walk d = v T sin(t / T) starts at speed v and turns back after pi T / 2 s, so a long clip
// stays within +-5 m of the origin (a capture volume) instead of drifting away.
constexpr double kWalkTime = 10.0;  // s

// s(t) = sum_k sin(2 pi f_k t + phi_k) / sqrt(K).
struct Signal {
  double frequency[kSinusoids];
  double phase[kSinusoids];

  void Draw(double max_frequency, Random* random) {
    for (int k = 0; k < kSinusoids; ++k) {
      frequency[k] = random->Uniform(0.1, 1.0) * max_frequency;
      phase[k] = random->Uniform(0, 2 * kPi);
    }
  }
  void Evaluate(double t, double* value, double* derivative) const {
    const double scale = 1.0 / std::sqrt(static_cast<double>(kSinusoids));
    *value = 0;
    *derivative = 0;
    for (int k = 0; k < kSinusoids; ++k) {
      const double w = 2 * kPi * frequency[k];
      *value += scale * std::sin(w * t + phase[k]);
      *derivative += scale * w * std::cos(w * t + phase[k]);
    }
  }
};

// q = centre + d tanh(x / d), d = room_up for x >= 0 and room_down for x < 0: C^2 at x = 0 (both
// halves have slope 1 and curvature 0 there) and strictly inside (centre - room_down,
// centre + room_up).
struct Squash {
  double centre = 0, room_down = 1, room_up = 1;
  void Apply(double x, double dx, double* q, double* dq) const {
    const double d = x >= 0 ? room_up : room_down;
    const double th = std::tanh(x / d);
    *q = centre + d * th;
    *dq = (1 - th * th) * dx;
  }
};

struct FastMovement {
  int dof;
  double start, duration, height;
  // h sin^4(pi u), u = (t - start) / duration in [0, 1]: C^3 at both ends.
  void Evaluate(double t, double* value, double* derivative) const {
    const double u = (t - start) / duration;
    if (u <= 0 || u >= 1) return;
    const double s = std::sin(kPi * u), c = std::cos(kPi * u);
    *value += height * s * s * s * s;
    *derivative += height * 4 * s * s * s * c * kPi / duration;
  }
};

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Every marker at every frame of capture->truth, all visible.
void MarkersFromTruth(const kinematics::Model& model, SynthCapture* capture) {
  io::MarkerData& markers = capture->markers;
  markers.names.clear();
  for (const auto& marker : model.markers()) markers.names.push_back(marker.name);
  const int frames = static_cast<int>(capture->times.size());
  markers.Resize(frames);
  std::vector<Eigen::Vector3d> p_WM;
  for (int f = 0; f < frames; ++f) {
    kinematics::MarkerPositions(model, capture->truth.row(f).transpose(), &p_WM);
    for (int m = 0; m < model.num_markers(); ++m) {
      markers.positions[static_cast<size_t>(f) * model.num_markers() + m] = p_WM[m];
      markers.visible[static_cast<size_t>(f) * model.num_markers() + m] = 1;
    }
  }
}

Json OptionsJson(const SynthOptions& o) {
  Json j;
  j["duration_s"] = o.duration_s;
  j["rate_hz"] = o.rate_hz;
  j["bandwidth_hz"] = o.bandwidth_hz;
  j["amplitude"] = o.amplitude;
  j["fast_movements"] = o.fast_movements;
  j["fast_duration_s"] = o.fast_duration_s;
  j["noise_mm"] = o.noise_mm;
  j["occlusion_rate"] = o.occlusion_rate;
  j["gap_mean_s"] = o.gap_mean_s;
  j["limb_dropouts"] = o.limb_dropouts;
  j["dropout_s"] = o.dropout_s;
  j["outlier_fraction"] = o.outlier_fraction;
  j["outlier_mm"] = o.outlier_mm;
  j["label_swaps"] = o.label_swaps;
  j["swap_s"] = o.swap_s;
  j["seed"] = o.seed;
  return j;
}

Json BaseDescription(const kinematics::Model& model,
                     const SynthOptions& options,
                     const SynthCapture& capture) {
  Json j;
  j["generator"] = "wavefit synth";
  j["model"] = model.source().empty() ? model.name() : model.source();
  j["options"] = OptionsJson(options);
  j["frames"] = static_cast<int>(capture.times.size());
  j["rate_hz"] = capture.markers.rate;
  j["start_time_s"] = capture.times.empty() ? 0.0 : capture.times.front();
  j["markers"] = capture.markers.names;
  j["dofs"] = model.dof_names();
  j["frame_ranges"] = "start inclusive, end exclusive, 0-based frame indices";
  return j;
}

}  // namespace

bool SynthOptions::IsValid(std::string* error) const {
  auto positive = [&](const char* name, double value, double max) {
    if (std::isfinite(value) && value > 0 && value <= max) return true;
    return Fail(
        error, std::string(name) + " must be > 0 and <= " + Number(max) + ", got " + Number(value));
  };
  auto in_range = [&](const char* name, double value, double lo, double hi) {
    if (std::isfinite(value) && value >= lo && value <= hi) return true;
    return Fail(error,
                std::string(name) + " must be in [" + Number(lo) + ", " + Number(hi) + "], got " +
                    Number(value));
  };
  auto count = [&](const char* name, int value) {
    if (value >= 0 && value <= 100000) return true;
    return Fail(error, std::string(name) + " must be in [0, 100000], got " + std::to_string(value));
  };
  if (!positive("duration_s", duration_s, 1e6) || !positive("rate_hz", rate_hz, 1e5)) return false;
  if (duration_s * rate_hz > 1e7) {
    return Fail(error,
                "duration_s * rate_hz must be <= 1e7 frames, got " + Number(duration_s * rate_hz));
  }
  return positive("bandwidth_hz", bandwidth_hz, 1e4) && in_range("amplitude", amplitude, 0, 1) &&
         count("fast_movements", fast_movements) &&
         positive("fast_duration_s", fast_duration_s, 1e6) &&
         in_range("noise_mm", noise_mm, 0, 1e6) &&
         in_range("occlusion_rate", occlusion_rate, 0, 1e4) &&
         positive("gap_mean_s", gap_mean_s, 1e6) && count("limb_dropouts", limb_dropouts) &&
         positive("dropout_s", dropout_s, 1e6) &&
         in_range("outlier_fraction", outlier_fraction, 0, 1) &&
         in_range("outlier_mm", outlier_mm, 0, 1e6) && count("label_swaps", label_swaps) &&
         positive("swap_s", swap_s, 1e6);
}

namespace {

// Per DOF: the amplitude of its signal x and the squashing of x into its range.
void DofRanges(const kinematics::Model& model,
               const SynthOptions& options,
               std::vector<double>* amplitude,
               std::vector<Squash>* squash) {
  const int num_dofs = model.num_dofs();
  amplitude->resize(num_dofs);
  squash->resize(num_dofs);
  for (int d = 0; d < 6; ++d) {
    const bool yaw = d == 2, tilt = d < 2;
    (*amplitude)[d] = yaw ? kYawAmplitude : tilt ? kTiltAmplitude : d == 5 ? kHeightSway : kSway;
    const double room = yaw ? kYawLimit : tilt ? kTiltLimit : 1e9;  // translations: no squashing
    (*squash)[d] = Squash{d == 5 ? kPelvisHeight : 0.0, room, room};
  }
  for (int d = 6; d < num_dofs; ++d) {
    const kinematics::JointLimits& limits = model.dof_limits(d);
    if (limits.has_position && limits.upper > limits.lower) {
      const double range = limits.upper - limits.lower, margin = 0.02 * range;
      const double centre = std::clamp(0.0, limits.lower + 0.1 * range, limits.upper - 0.1 * range);
      (*squash)[d] = Squash{centre, centre - limits.lower - margin, limits.upper - margin - centre};
      (*amplitude)[d] = options.amplitude * 0.5 * range;
    } else if (limits.has_position) {  // empty range: fixed
      (*squash)[d] = Squash{limits.lower, 1e-300, 1e-300};
      (*amplitude)[d] = 0;
    } else {
      (*squash)[d] = Squash{0.0, 1.0, 1.0};
      (*amplitude)[d] = options.amplitude;
    }
  }
}

// Fast movements on limb joints with room to move (any joint without limbs), drawn from
// `random`; `description` receives them.
std::vector<FastMovement> DrawFastMovements(const kinematics::Model& model,
                                            const SynthOptions& options,
                                            const std::vector<double>& amplitude,
                                            const std::vector<Squash>& squash,
                                            double duration,
                                            Random* random,
                                            Json* description) {
  std::vector<int> candidates;
  for (const kinematics::Limb& limb : kinematics::FindLimbs(model))
    candidates.insert(candidates.end(), limb.dofs.begin(), limb.dofs.end());
  if (candidates.empty()) {
    for (int d = 6; d < model.num_dofs(); ++d) candidates.push_back(d);
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(
      std::remove_if(candidates.begin(),
                     candidates.end(),
                     [&](int d) { return amplitude[d] == 0 && model.dof_limits(d).has_position; }),
      candidates.end());
  std::vector<FastMovement> fast;
  *description = Json::array();
  for (int k = 0; k < options.fast_movements && !candidates.empty(); ++k) {
    const int dof = candidates[random->Index(static_cast<int>(candidates.size()))];
    const double length = std::min(options.fast_duration_s, duration);
    const double start = random->Uniform(0, duration - length);
    const double height = squash[dof].room_up >= squash[dof].room_down ? kFastHeight : -kFastHeight;
    fast.push_back(FastMovement{dof, start, length, height});
    description->push_back({{"dof", model.dof_names()[dof]},
                            {"start_s", start},
                            {"duration_s", length},
                            {"height", height}});
  }
  return fast;
}

// The random motion: each DOF's signal, its fast movements, squashed into its range; the base
// translation walks back and forth at `velocity` besides.
struct RandomMotion {
  std::vector<Signal> signals;
  double velocity[2];  // m/s
  std::vector<double> amplitude;
  std::vector<Squash> squash;
  std::vector<FastMovement> fast;

  // q and dq/dt of DOF d at time t.
  void Evaluate(int d, double t, double* q, double* dq) const {
    double s, ds;
    signals[d].Evaluate(t, &s, &ds);
    double x = amplitude[d] * s, dx = amplitude[d] * ds;
    for (const FastMovement& movement : fast) {
      if (movement.dof == d) movement.Evaluate(t, &x, &dx);
    }
    if (d == 3 || d == 4) {  // walk (back and forth, within +-kWalkTime * speed) + sway
      *q = velocity[d - 3] * kWalkTime * std::sin(t / kWalkTime) + x;
      *dq = velocity[d - 3] * std::cos(t / kWalkTime) + dx;
    } else if (d == 5) {
      *q = kPelvisHeight + x;
      *dq = dx;
    } else {
      squash[d].Apply(x, dx, q, dq);
    }
  }
};

}  // namespace

bool SynthesizeCapture(const kinematics::Model& model,
                       const SynthOptions& options,
                       SynthCapture* capture,
                       std::string* error) {
  if (!options.IsValid(error)) return false;
  if (model.num_markers() == 0) return Fail(error, "the model has no markers (load a marker set)");
  const int frames = static_cast<int>(std::floor(options.duration_s * options.rate_hz + 1e-9)) + 1;
  const int num_dofs = model.num_dofs();
  *capture = SynthCapture();
  capture->times.resize(frames);
  for (int f = 0; f < frames; ++f) capture->times[f] = f / options.rate_hz;

  // The draws in a fixed order (signals, walk, fast movements): a seed gives one capture.
  Random random(options.seed, kMotion);
  RandomMotion motion;
  const double base_bandwidth = std::min(options.bandwidth_hz, 0.5);
  motion.signals.resize(num_dofs);
  for (int d = 0; d < num_dofs; ++d)
    motion.signals[d].Draw(d < 6 ? base_bandwidth : options.bandwidth_hz, &random);
  const double walk_speed = random.Uniform(0, kMaxWalkSpeed);
  const double walk_direction = random.Uniform(0, 2 * kPi);
  motion.velocity[0] = walk_speed * std::cos(walk_direction);
  motion.velocity[1] = walk_speed * std::sin(walk_direction);
  DofRanges(model, options, &motion.amplitude, &motion.squash);
  Json fast_json;
  const double duration = (frames - 1) / options.rate_hz;
  motion.fast =
      DrawFastMovements(model, options, motion.amplitude, motion.squash, duration, &random, &fast_json);

  capture->truth.resize(frames, num_dofs);
  capture->truth_velocity.resize(frames, num_dofs);
  for (int f = 0; f < frames; ++f) {
    for (int d = 0; d < num_dofs; ++d) {
      motion.Evaluate(d, capture->times[f], &capture->truth(f, d), &capture->truth_velocity(f, d));
    }
  }

  io::MarkerData& markers = capture->markers;
  markers.source = "synthetic";
  markers.source_units = "m";
  markers.rate = options.rate_hz;
  markers.start_time = 0;
  MarkersFromTruth(model, capture);
  Json description = BaseDescription(model, options, *capture);
  description["truth"] = "random";
  description["walk_initial_velocity_m_s"] = {motion.velocity[0], motion.velocity[1]};
  description["fast_movements"] = std::move(fast_json);
  internal::CorruptCapture(model, options, capture, &description);
  capture->description_json = description.dump(2);
  return true;
}

bool SynthesizeFromTrajectory(const kinematics::Model& model,
                              const std::vector<double>& times,
                              const Eigen::MatrixXd& truth,
                              const SynthOptions& options,
                              SynthCapture* capture,
                              std::string* error) {
  if (!options.IsValid(error)) return false;
  if (model.num_markers() == 0) return Fail(error, "the model has no markers (load a marker set)");
  const int frames = static_cast<int>(times.size());
  if (frames < 2)
    return Fail(error, "the trajectory needs at least 2 frames, got " + std::to_string(frames));
  if (truth.rows() != frames || truth.cols() != model.num_dofs()) {
    return Fail(error,
                "the trajectory is " + std::to_string(truth.rows()) + " x " +
                    std::to_string(truth.cols()) + ", expected " + std::to_string(frames) +
                    " frames x " + std::to_string(model.num_dofs()) + " DOFs");
  }
  if (!truth.allFinite()) return Fail(error, "the trajectory has a value that is not finite");
  const double step = (times.back() - times.front()) / (frames - 1);
  if (!std::isfinite(step) || !(step > 0))
    return Fail(error, "the trajectory's times must increase");
  for (int f = 0; f < frames; ++f) {
    if (!std::isfinite(times[f]) || std::abs(times[f] - (times.front() + f * step)) > 1e-6 * step) {
      return Fail(error,
                  "the trajectory's times must be evenly spaced (frame " + std::to_string(f) +
                      " at " + Number(times[f]) + " s)");
    }
  }
  *capture = SynthCapture();
  capture->times = times;
  capture->truth = truth;
  capture->truth_velocity =
      SampledTrajectory(times, truth, model.dof_names()).Evaluate(times, 1);
  io::MarkerData& markers = capture->markers;
  markers.source = "synthetic";
  markers.source_units = "m";
  markers.rate = 1.0 / step;
  markers.start_time = times.front();
  MarkersFromTruth(model, capture);
  Json description = BaseDescription(model, options, *capture);
  description["truth"] = "trajectory";
  internal::CorruptCapture(model, options, capture, &description);
  capture->description_json = description.dump(2);
  return true;
}

bool WriteSynthCapture(const std::string& directory,
                       const kinematics::Model& model,
                       const SynthCapture& capture,
                       std::string* error) {
  if (capture.truth.cols() != model.num_dofs() ||
      capture.truth.rows() != static_cast<int>(capture.times.size())) {
    return Fail(error, directory + ": the capture does not match the model's DOFs");
  }
  if (!io::MakeDirectories(directory, error)) return false;
  const std::string prefix =
      directory.empty() || directory.back() == '/' ? directory : directory + "/";
  return io::WriteTrc(prefix + "markers.trc", capture.markers, error) &&
         WriteTrajectoryCsv(
             prefix + "truth.csv", model.dof_names(), capture.times, capture.truth, error) &&
         io::WriteFileAtomically(prefix + "synth.json", capture.description_json + "\n", error);
}

}  // namespace wavefit::core
