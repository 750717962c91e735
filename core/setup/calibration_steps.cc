#include "core/setup/calibration_steps.h"

#include <cmath>

#include "core/io/printf_text.h"
#include "core/setup/marker_placement.h"

namespace wavefit::core {

bool CalibrateAndWrite(const std::string& source,
                       const Observations& observations,
                       const CalibrationOptions& options,
                       const std::string& directory,
                       const CalibrationNote& note,
                       kinematics::Model* model,
                       std::string* error) {
  CalibrationResult result;
  if (!Calibrate(*model, observations, options, &result, error)) {
    *error = source + ": " + *error;
    return false;
  }
  if (result.static_trial) {
    note(io::PrintfText("%s is a static trial (joint range %.1f deg): solved as one averaged frame, offsets held by their "
                "priors, scales from the marker distances",
                source.c_str(), result.joint_range_rad * 180 / M_PI),
         false);
  }
  kinematics::Model calibrated = *model;
  if (!ApplyCalibration(result, &calibrated, error)) return false;
  if (!WriteCalibratedModel(directory, calibrated, options.marker_stiffness, result, error)) return false;
  for (const ScaleGroup& group : result.groups) {
    note(io::PrintfText("scale %-28s %.4f (%.1f -> %.1f mm)", group.name.c_str(), group.scale, group.length_before_m * 1e3,
                group.length_after_m * 1e3),
         false);
  }
  double largest = 0;
  std::string largest_name;
  for (const MarkerCalibration& m : result.markers) {
    if (m.change_m > largest) {
      largest = m.change_m;
      largest_name = m.name;
    }
  }
  note(io::PrintfText("calibration: %zu frames, %d observations, marker RMS %.2f -> %.2f mm (per-frame mean %.2f -> %.2f "
              "mm), largest offset change %.1f mm (%s), %d iterations (%s), %.2f s -> %s/",
              result.frames.size(), result.observations, result.rms_before_m * 1e3, result.rms_after_m * 1e3,
              result.mean_frame_rms_before_m * 1e3, result.mean_frame_rms_after_m * 1e3, largest * 1e3,
              largest_name.c_str(), result.iterations, result.termination.c_str(), result.seconds,
              directory.c_str()),
       true);
  *model = std::move(calibrated);
  return true;
}

bool PlaceLinksOnlyMarkers(const std::string& source,
                           const Observations& observations,
                           const std::string& neutral_source,
                           const Observations& neutral,
                           const std::vector<std::string>& links_only,
                           const FrameIkOptions& ik,
                           const std::map<std::string, double>& marker_stiffness,
                           const CalibrationNote& note,
                           kinematics::Model* model,
                           std::string* error) {
  MarkerPlacementOptions options;
  options.calibration.ik = ik;
  options.calibration.marker_stiffness = marker_stiffness;
  kinematics::Model placed;
  MarkerPlacementResult result;
  bool with_neutral = neutral.num_frames() > 0;
  bool placed_ok = PlaceMarkers(*model, links_only, observations, neutral, options, &placed, &result, error);
  // A first trial that moves was meant as another calibration trial, not as the neutral pose.
  if (!placed_ok && with_neutral && error->find("the neutral trial moves") != std::string::npos) {
    note("warning: " + neutral_source + ": " + *error + ": offsets placed without a neutral pose", false);
    with_neutral = false;
    placed_ok = PlaceMarkers(*model, links_only, observations, options, &placed, &result, error);
  }
  if (!placed_ok) {
    *error = (error->find("neutral") != std::string::npos ? neutral_source : source) + ": " + *error;
    return false;
  }
  note(io::PrintfText("%zu marker offsets placed from %s%s%s (%d frames, marker RMS %.2f mm)", links_only.size(),
              source.c_str(), with_neutral ? " with the neutral pose of " : "",
              with_neutral ? neutral_source.c_str() : "", result.frames, result.rms_m * 1e3),
       false);
  *model = std::move(placed);
  return true;
}

}  // namespace wavefit::core
