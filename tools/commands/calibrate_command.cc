// wavefit calibrate: performer calibration - segment scales and marker offsets
// estimated from a capture jointly with the poses; writes a reusable calibrated model.

#include "tools/commands/calibrate_command.h"

#include <gflags/gflags.h>

#include <cmath>
#include <cstdio>

#include "core/io/atomic_file.h"
#include "core/marker_placement.h"
#include "tools/command.h"
#include "tools/flags.h"

DEFINE_bool(symmetric_scales, true, "Calibration: left and right joint offsets (names differing in an l/r/left/right token) share one scale.");
DEFINE_int32(calibration_frames, 200, "Calibration: at most this many frames, spread evenly over the calibration data.");
DEFINE_double(offset_stiffness, 0.1, "Calibration: stiffness of the prior holding a marker offset near the marker set's (markers without a 'stiffness' column value); moving a marker by d must lower its mean squared error by (stiffness d)^2.");
DEFINE_double(scale_stiffness, 0.1, "Calibration: stiffness of the prior holding scales near 1; a bone length change D costs like one marker stiffness*D off in every frame.");
DEFINE_int32(calibration_iterations, 200, "Calibration: maximum Ceres iterations of the joint solve.");
DEFINE_bool(calibrate_scales, true, "Calibration: estimate segment scales.");
DEFINE_bool(calibrate_offsets, true, "Calibration: estimate marker offsets.");

namespace wavefit::tools {

bool CalibrationOptionsFromFlags(core::CalibrationOptions* options, std::string* error) {
  if (FLAGS_calibration_frames < 1) {
    *error = "--calibration_frames must be >= 1, got " + std::to_string(FLAGS_calibration_frames);
    return false;
  }
  if (!(FLAGS_offset_stiffness >= 0) || !std::isfinite(FLAGS_offset_stiffness)) {
    *error = "--offset_stiffness must be >= 0, got " + std::to_string(FLAGS_offset_stiffness);
    return false;
  }
  if (!(FLAGS_scale_stiffness >= 0) || !std::isfinite(FLAGS_scale_stiffness)) {
    *error = "--scale_stiffness must be >= 0, got " + std::to_string(FLAGS_scale_stiffness);
    return false;
  }
  if (FLAGS_calibration_iterations < 1) {
    *error = "--calibration_iterations must be >= 1, got " + std::to_string(FLAGS_calibration_iterations);
    return false;
  }
  if (!FLAGS_calibrate_scales && !FLAGS_calibrate_offsets) {
    *error = "--calibrate_scales and --calibrate_offsets are both false: nothing to calibrate";
    return false;
  }
  options->symmetric_scales = FLAGS_symmetric_scales;
  options->max_frames = FLAGS_calibration_frames;
  options->offset_stiffness = FLAGS_offset_stiffness;
  options->scale_stiffness = FLAGS_scale_stiffness;
  options->max_iterations = FLAGS_calibration_iterations;
  options->estimate_scales = FLAGS_calibrate_scales;
  options->estimate_offsets = FLAGS_calibrate_offsets;
  return options->IsValid(error);
}

bool CalibrateAndWrite(const std::string& command,
                       const std::string& source,
                       const core::Observations& observations,
                       const core::CalibrationOptions& options,
                       const std::string& directory,
                       kinematics::Model* model,
                       std::string* error) {
  core::CalibrationResult result;
  if (!core::Calibrate(*model, observations, options, &result, error)) {
    *error = source + ": " + *error;
    return false;
  }
  if (result.static_trial) {
    std::fprintf(stderr,
                 "wavefit %s: %s is a static trial (joint range %.1f deg): solved as one averaged frame, offsets held "
                 "by their priors, scales from the marker distances\n",
                 command.c_str(), source.c_str(), result.joint_range_rad * 180 / M_PI);
  }
  kinematics::Model calibrated = *model;
  if (!core::ApplyCalibration(result, &calibrated, error)) return false;
  if (!core::WriteCalibratedModel(directory, calibrated, result, error)) return false;
  for (const core::ScaleGroup& group : result.groups) {
    std::fprintf(stderr, "wavefit %s: scale %-28s %.4f (%.1f -> %.1f mm)\n", command.c_str(), group.name.c_str(),
                 group.scale, group.length_before_m * 1e3, group.length_after_m * 1e3);
  }
  double largest = 0;
  std::string largest_name;
  for (const core::MarkerCalibration& m : result.markers) {
    if (m.change_m > largest) {
      largest = m.change_m;
      largest_name = m.name;
    }
  }
  std::printf("calibration: %zu frames, %d observations, marker RMS %.2f -> %.2f mm (per-frame mean %.2f -> %.2f mm), "
              "largest offset change %.1f mm (%s), %d iterations (%s), %.2f s -> %s/\n",
              result.frames.size(), result.observations, result.rms_before_m * 1e3, result.rms_after_m * 1e3,
              result.mean_frame_rms_before_m * 1e3, result.mean_frame_rms_after_m * 1e3, largest * 1e3,
              largest_name.c_str(), result.iterations, result.termination.c_str(), result.seconds,
              directory.c_str());
  *model = std::move(calibrated);
  return true;
}

bool PlaceLinksOnlyMarkers(const std::string& command,
                           const std::string& source,
                           const core::Observations& observations,
                           const std::string& neutral_source,
                           const core::Observations& neutral,
                           const std::vector<std::string>& links_only,
                           const core::FrameIkOptions& ik,
                           kinematics::Model* model,
                           std::string* error) {
  core::MarkerPlacementOptions options;
  options.calibration.ik = ik;
  kinematics::Model placed;
  core::MarkerPlacementResult result;
  bool with_neutral = neutral.num_frames() > 0;
  bool placed_ok = core::PlaceMarkers(*model, links_only, observations, neutral, options, &placed, &result, error);
  // A first trial that moves was meant as another calibration trial, not as the neutral pose.
  if (!placed_ok && with_neutral && error->find("the neutral trial moves") != std::string::npos) {
    std::fprintf(stderr, "wavefit %s: warning: %s: %s: offsets placed without a neutral pose\n", command.c_str(),
                 neutral_source.c_str(), error->c_str());
    with_neutral = false;
    placed_ok = core::PlaceMarkers(*model, links_only, observations, options, &placed, &result, error);
  }
  if (!placed_ok) {
    *error = (error->find("neutral") != std::string::npos ? neutral_source : source) + ": " + *error;
    return false;
  }
  std::fprintf(stderr, "wavefit %s: %zu marker offsets placed from %s%s%s (%d frames, marker RMS %.2f mm)\n",
               command.c_str(), links_only.size(), source.c_str(), with_neutral ? " with the neutral pose of " : "",
               with_neutral ? neutral_source.c_str() : "", result.frames, result.rms_m * 1e3);
  *model = std::move(placed);
  return true;
}

namespace {

int RunCalibrate(const std::vector<std::string>& args) {
  const std::string kName = "calibrate";
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (FLAGS_markers.empty()) return Fail(kName, "--markers=FILE.c3d|FILE.trc is required (the calibration trial)");
  if (FLAGS_out.empty()) return Fail(kName, "--out=DIR is required");
  std::string error;
  core::CalibrationOptions options;
  if (FLAGS_seed < 0) return Fail(kName, "--seed must be >= 0");
  options.ik.seed = static_cast<uint32_t>(FLAGS_seed);
  if (!CalibrationOptionsFromFlags(&options, &error)) return Fail(kName, error);
  kinematics::Model model;
  std::vector<std::string> links_only;
  if (!LoadModelFromFlags(kName, /*require_markerset=*/true, &model, &error, &links_only)) return Fail(kName, error);
  core::Observations observations;
  if (!LoadObservationsFromFlags(kName, FLAGS_markers, FLAGS_start, FLAGS_end, model, &observations, &error)) {
    return Fail(kName, error);
  }
  if (!links_only.empty() &&
      !PlaceLinksOnlyMarkers(kName, FLAGS_markers, observations, "", core::Observations(), links_only, options.ik,
                             &model, &error)) {
    return Fail(kName, error);
  }
  if (!CalibrateAndWrite(kName, FLAGS_markers, observations, options, FLAGS_out, &model, &error)) {
    return Fail(kName, error);
  }
  return 0;
}

std::vector<std::string> CalibrateSharedFlags() {
  std::vector<std::string> flags = {"markers", "model", "markerset", "out", "scale", "link_scales",
                                    "marker_map", "start", "end", "seed"};
  for (const char* flag : kCalibrationFlags) flags.push_back(flag);
  return flags;
}

WAVEFIT_REGISTER_COMMAND(calibrate, Command{
    "calibrate",
    "Calibrate the performer: segment scales and marker offsets from a capture; writes model.urdf, markerset.csv, calibration.json.",
    "--markers=FILE.c3d|FILE.trc --model=FILE.urdf --markerset=FILE.csv --out=DIR [--start=S --end=S] [flags]",
    __FILE__,
    CalibrateSharedFlags(),
    &RunCalibrate,
    nullptr});

}  // namespace
}  // namespace wavefit::tools
