// wavefit synth: a synthetic capture with known ground truth (TRC + truth CSV + JSON).

#include <gflags/gflags.h>

#include <cstdio>
#include <map>
#include <utility>

#include "core/fit/trajectory.h"
#include "core/synth/synth.h"
#include "kinematics/marker_set.h"
#include "kinematics/scaling.h"
#include "kinematics/urdf_loader.h"
#include "tools/cli/command.h"
#include "tools/cli/flags.h"

DEFINE_double(duration, 5.0, "Length of the synthetic clip, s (ignored with --truth).");
DEFINE_double(synth_rate, 60.0, "Frame rate of the synthetic capture, Hz (ignored with --truth).");
DEFINE_double(bandwidth_hz, 1.0, "Highest frequency of the smooth random joint motion, Hz.");
DEFINE_double(amplitude,
              0.35,
              "Fraction of each joint's half-range used by the random motion, 0..1.");
DEFINE_int32(fast_movements, 1, "Localised fast movements (0.8 rad bumps on random limb joints).");
DEFINE_double(fast_duration_s, 0.3, "Length of each fast movement, s.");
DEFINE_double(noise_mm, 0.0, "Gaussian marker noise, standard deviation per coordinate, mm.");
DEFINE_double(occlusion_rate, 0.0, "Occlusion gaps per marker per second.");
DEFINE_double(gap_mean_s, 0.2, "Mean occlusion gap length, s (exponential).");
DEFINE_int32(limb_dropouts, 0, "Dropouts of all markers of one random arm or leg.");
DEFINE_double(dropout_s, 0.5, "Length of each limb dropout, s.");
DEFINE_double(outlier_fraction, 0.0, "Fraction of visible samples displaced by --outlier_mm.");
DEFINE_double(outlier_mm, 50.0, "Displacement of an outlier, mm.");
DEFINE_int32(label_swaps, 0, "Pairs of nearby markers whose labels are swapped for --swap_s.");
DEFINE_double(swap_s, 0.25, "Length of each label swap, s.");
DEFINE_string(
    truth,
    "",
    "Trajectory CSV (time,<model DOF names>) to use as ground truth instead of random motion.");

namespace wavefit::tools {
namespace {

// SynthOptions::IsValid names the field first; the user typed the flag.
std::string FlagError(const std::string& error) {
  static const std::map<std::string, std::string> kFlags = {
      {"duration_s", "--duration"},
      {"rate_hz", "--synth_rate"},
      {"bandwidth_hz", "--bandwidth_hz"},
      {"amplitude", "--amplitude"},
      {"fast_movements", "--fast_movements"},
      {"fast_duration_s", "--fast_duration_s"},
      {"noise_mm", "--noise_mm"},
      {"occlusion_rate", "--occlusion_rate"},
      {"gap_mean_s", "--gap_mean_s"},
      {"limb_dropouts", "--limb_dropouts"},
      {"dropout_s", "--dropout_s"},
      {"outlier_fraction", "--outlier_fraction"},
      {"outlier_mm", "--outlier_mm"},
      {"label_swaps", "--label_swaps"},
      {"swap_s", "--swap_s"}};
  const std::string field = error.substr(0, error.find(' '));
  if (field == "duration_s * rate_hz") return error;
  const auto it = kFlags.find(field);
  if (it == kFlags.end()) return error;
  return it->second + error.substr(field.size());
}

int RunSynth(const std::vector<std::string>& args) {
  const std::string kName = "synth";
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (FLAGS_out.empty()) return Fail(kName, "--out=DIR is required");
  if (FLAGS_seed < 0) return Fail(kName, "--seed must be >= 0, got " + std::to_string(FLAGS_seed));

  core::SynthOptions options;
  options.duration_s = FLAGS_duration;
  options.rate_hz = FLAGS_synth_rate;
  options.bandwidth_hz = FLAGS_bandwidth_hz;
  options.amplitude = FLAGS_amplitude;
  options.fast_movements = FLAGS_fast_movements;
  options.fast_duration_s = FLAGS_fast_duration_s;
  options.noise_mm = FLAGS_noise_mm;
  options.occlusion_rate = FLAGS_occlusion_rate;
  options.gap_mean_s = FLAGS_gap_mean_s;
  options.limb_dropouts = FLAGS_limb_dropouts;
  options.dropout_s = FLAGS_dropout_s;
  options.outlier_fraction = FLAGS_outlier_fraction;
  options.outlier_mm = FLAGS_outlier_mm;
  options.label_swaps = FLAGS_label_swaps;
  options.swap_s = FLAGS_swap_s;
  options.seed = static_cast<uint32_t>(FLAGS_seed);
  std::string error;
  if (!options.IsValid(&error)) return Fail(kName, FlagError(error));

  kinematics::Model model;
  if (!LoadModelFromFlags(kName, /*require_markerset=*/true, &model, &error)) return Fail(kName, error);

  core::SynthCapture capture;
  if (FLAGS_truth.empty()) {
    if (!core::SynthesizeCapture(model, options, &capture, &error))
      return Fail(kName, FlagError(error));
  } else {
    std::vector<std::string> names;
    std::vector<double> times;
    Eigen::MatrixXd values;
    if (!core::ReadTrajectoryCsv(FLAGS_truth, &names, &times, &values, &error))
      return Fail(kName, error);
    std::map<std::string, int> column;
    for (size_t c = 0; c < names.size(); ++c) {
      if (!column.emplace(names[c], static_cast<int>(c)).second) {
        return Fail(kName, FLAGS_truth + ": duplicate column '" + names[c] + "'");
      }
    }
    Eigen::MatrixXd truth(values.rows(), model.num_dofs());
    for (int d = 0; d < model.num_dofs(); ++d) {
      const auto it = column.find(model.dof_names()[d]);
      if (it == column.end()) {
        return Fail(kName,
                    FLAGS_truth + ": no column for the model's DOF '" + model.dof_names()[d] + "'");
      }
      truth.col(d) = values.col(it->second);
    }
    if (!core::SynthesizeFromTrajectory(model, times, truth, options, &capture, &error)) {
      return Fail(kName, FLAGS_truth + ": " + FlagError(error));
    }
  }
  if (!core::WriteSynthCapture(FLAGS_out, model, capture, &error)) return Fail(kName, error);

  const io::MarkerData& data = capture.markers;
  size_t visible = 0;
  for (uint8_t v : data.visible) visible += v != 0;
  std::printf(
      "synth: %d frames at %g Hz, %d markers, %d DOFs, %.1f%% visible, noise %g mm -> "
      "%s/{markers.trc,truth.csv,synth.json}\n",
      data.num_frames(),
      data.rate,
      data.num_markers(),
      model.num_dofs(),
      data.visible.empty() ? 100.0 : 100.0 * visible / data.visible.size(),
      options.noise_mm,
      FLAGS_out.c_str());
  return 0;
}

}  // namespace

WAVEFIT_REGISTER_COMMAND(
    synth,
    Command{"synth",
            "Write a synthetic capture with known joint trajectory (TRC, truth CSV, JSON).",
            "--model=FILE.urdf --markerset=FILE.csv --out=DIR [--duration=S --synth_rate=HZ "
            "--noise_mm=MM --occlusion_rate=R ... --seed=N | --truth=CSV]",
            __FILE__,
            {"model", "markerset", "out", "seed", "scale", "link_scales"},
            &RunSynth});

}  // namespace wavefit::tools
