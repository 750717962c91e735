#pragma once

// Synthetic motion captures with a known ground truth: a joint
// trajectory q(t) -> marker positions by forward kinematics (paper eq. 1) -> corruption (noise,
// occlusion gaps, whole-limb dropouts, outliers, swapped labels). Every accuracy claim of the
// solvers is measured on these.
//
// The random motion, per DOF (units: rad or m, s):
//  - a sum of 5 sinusoids s(t) = sum_k sin(2 pi f_k t + phi_k) / sqrt(5), f_k uniform in
//    [0.1, 1] * bandwidth_hz, phi_k uniform (RMS 1/sqrt(2), like one unit sine);
//  - plus `fast_movements` bumps h sin^4(pi (t - t0) / fast_duration_s) on random limb joints
//    (|h| = 0.8 rad towards the side of the range with more room; C^3 at their ends);
//  - x = amplitude * half_range * s(t) + bumps, mapped into the joint range by the squashing
//    q = c + d tanh(x / d) (C-infinity except at x = 0, where it is C^2), d = the room between the
//    centre c and the limit (minus a 2 % margin) on the side x points to. The centre c is 0 (a
//    standing pose) clamped into [lower + 10 % of range, upper - 10 %], so one-sided joints such
//    as knees and elbows flex positive. q therefore never leaves (lower, upper).
//    Joints without position limits use +-1 rad around 0.
//  - base: yaw within +-60 deg, roll/pitch within +-10 deg (same squashing, |r| < 62 deg), a
//    slow walk v T sin(t / T), T = 10 s (random direction, initial speed 0 - 0.5 m/s, so within
//    +-5 m of the origin) plus 0.2 m (amplitude) of slow sway in x/y, pelvis height
//    0.93 m + 2 cm s(t). The base uses frequencies up to min(bandwidth_hz, 0.5 Hz).
// truth_velocity is the analytic derivative of all this.
//
// Randomness: std::mt19937 seeded by std::seed_seq{seed, stage} for each stage (motion, noise,
// gaps, dropouts, outliers, swaps), with uniform, normal (Box-Muller) and exponential deviates
// computed here rather than by <random>'s distributions, so a seed gives bit-identical results
// with any standard library, and changing e.g. noise_mm leaves the motion and gaps unchanged.
//
// Corruption, in this order, on the FK positions:
//  1. noise: N(0, noise_mm) per coordinate, every sample;
//  2. label swaps: a random marker and its nearest marker (at the interval's middle frame)
//     exchange positions for round(swap_s * rate) frames;
//  3. occlusion gaps, per marker an alternating renewal process: visible runs
//     Exp(mean 1 / occlusion_rate) s, gaps Exp(mean gap_mean_s) s (rounded to frames, at least
//     one), so the expected visible fraction is about 1 / (1 + occlusion_rate * gap_mean_s);
//  4. limb dropouts: all markers of one random limb missing for round(dropout_s * rate) frames;
//  5. outliers: round(outlier_fraction * visible samples) distinct visible samples displaced by
//     outlier_mm in a uniformly random direction.
// Missing samples have zero position and visible = 0 (as the readers store them).
// Limbs are kinematics::FindLimbs': dropouts pick among limbs with markers, fast movements
// among limb DOFs (all joint DOFs if there are no limbs).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/marker_data.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct SynthOptions {
  double duration_s = 5.0;    ///< Clip length, s: frames = floor(duration_s * rate_hz) + 1.
  double rate_hz = 60.0;      ///< Frame rate, Hz.
  double bandwidth_hz = 1.0;  ///< Highest frequency of the smooth random joint motion, Hz.
  /// Fraction of each joint's half-range used by the random motion (peak of an equivalent
  /// sine), around the centre described above. In [0, 1].
  double amplitude = 0.35;
  int fast_movements = 1;         ///< Localised fast bumps (0.8 rad) on random limb joints.
  double fast_duration_s = 0.3;   ///< Length of each bump, s.
  double noise_mm = 0.0;          ///< Gaussian marker noise, standard deviation per coordinate, mm.
  double occlusion_rate = 0.0;    ///< Gaps per marker per second of visible time.
  double gap_mean_s = 0.2;        ///< Mean gap length, s (exponential, at least one frame).
  int limb_dropouts = 0;          ///< Whole-limb dropouts.
  double dropout_s = 0.5;         ///< Length of each dropout, s.
  double outlier_fraction = 0.0;  ///< Fraction of samples turned into outliers, [0, 1].
  double outlier_mm = 50.0;       ///< Displacement of an outlier, mm.
  int label_swaps = 0;            ///< Pairs of nearby markers with swapped labels.
  double swap_s = 0.25;           ///< Length of each swap, s.
  uint32_t seed = 1;

  /// @returns false with `error` naming the field ("duration_s must be > 0, got -1").
  bool IsValid(std::string* error) const;
};

struct SynthCapture {
  /// names = the model's marker names (model order), positions in metres in the world frame,
  /// visibility mask; rate = the frame rate, start_time = times[0], source "synthetic",
  /// source_units "m".
  io::MarkerData markers;
  std::vector<double> times;       ///< s, one per frame.
  Eigen::MatrixXd truth;           ///< frames x model.num_dofs(), columns = model.dof_names().
  Eigen::MatrixXd truth_velocity;  ///< d truth / dt, same shape (analytic, or the natural
                                   ///< cubic spline's derivative for a given trajectory).
  /// What was done: options, model, frames, noise (measured RMS), gaps per marker
  /// ({"start", "end"} frames, end exclusive), dropouts, outliers, swaps, fast movements.
  std::string description_json;
};

/// Smooth random motion inside the joint limits, fast movements, markers by forward kinematics,
/// then corruption (see the file comment). Seeded, bit-reproducible.
/// @pre model has markers. @returns false with `error` for invalid options or a model without
/// markers; `*capture` is then unspecified.
bool SynthesizeCapture(const kinematics::Model& model,
                       const SynthOptions& options,
                       SynthCapture* capture,
                       std::string* error);

/// The same from a given truth trajectory: `times` (s, at least 2, evenly spaced to 1e-6 of a
/// frame; the rate is taken from them and options.duration_s / rate_hz are ignored) and `truth`
/// (times.size() x model.num_dofs(), model DOF order, finite). truth_velocity is the derivative
/// of the natural cubic spline through the samples.
bool SynthesizeFromTrajectory(const kinematics::Model& model,
                              const std::vector<double>& times,
                              const Eigen::MatrixXd& truth,
                              const SynthOptions& options,
                              SynthCapture* capture,
                              std::string* error);

/// Creates `directory` if needed and writes DIR/markers.trc (io::WriteTrc), DIR/truth.csv
/// (WriteTrajectoryCsv with the model's DOF names) and DIR/synth.json, each atomically.
/// @returns false with `error` naming the file that could not be written.
bool WriteSynthCapture(const std::string& directory,
                       const kinematics::Model& model,
                       const SynthCapture& capture,
                       std::string* error);

}  // namespace wavefit::core
