// wavefit calibrate: performer calibration - segment scales and marker offsets
// estimated from a capture jointly with the poses; writes a reusable calibrated model.

#include <gflags/gflags.h>

#include <cmath>
#include <cstdio>

#include "core/pipeline/fit_request.h"
#include "core/setup/calibration_steps.h"
#include "tools/cli/command.h"
#include "tools/cli/flags.h"

// The calibration flags are fit request options too (core/pipeline/option_table.h): their help
// and defaults are the table's.
DEFINE_bool(symmetric_scales, wavefit::tools::TableBool("symmetric_scales"), wavefit::tools::TableHelp("symmetric_scales"));
DEFINE_int32(calibration_frames, wavefit::tools::TableInt("calibration_frames"), wavefit::tools::TableHelp("calibration_frames"));
DEFINE_double(offset_stiffness, wavefit::tools::TableDouble("offset_stiffness"), wavefit::tools::TableHelp("offset_stiffness"));
DEFINE_double(scale_stiffness, wavefit::tools::TableDouble("scale_stiffness"), wavefit::tools::TableHelp("scale_stiffness"));
DEFINE_int32(calibration_iterations, wavefit::tools::TableInt("calibration_iterations"), wavefit::tools::TableHelp("calibration_iterations"));
DEFINE_bool(calibrate_scales, wavefit::tools::TableBool("calibrate_scales"), wavefit::tools::TableHelp("calibrate_scales"));
DEFINE_bool(calibrate_offsets, wavefit::tools::TableBool("calibrate_offsets"), wavefit::tools::TableHelp("calibrate_offsets"));

namespace wavefit::tools {

namespace {

int RunCalibrate(const std::vector<std::string>& args) {
  const std::string kName = "calibrate";
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (FLAGS_markers.empty()) return Fail(kName, "--markers=FILE.c3d|FILE.trc is required (the calibration trial)");
  if (FLAGS_out.empty()) return Fail(kName, "--out=DIR is required");
  std::string error;
  core::FitRequest request;
  if (!FitRequestFromFlags(&request, &error)) return Fail(kName, error);
  request.calibrate = true;
  if (!request.IsValid(&error, "--")) return Fail(kName, error);
  core::CalibrationOptions options = request.calibration;
  options.ik.seed = request.fit.frame_ik.seed;
  kinematics::Model model;
  std::vector<std::string> links_only;
  if (!LoadModelFromFlags(kName, /*require_markerset=*/true, &model, &error, &links_only, &options.marker_stiffness)) {
    return Fail(kName, error);
  }
  core::Observations observations;
  if (!LoadObservationsFromFlags(kName, FLAGS_markers, FLAGS_start, FLAGS_end, model, &observations, &error)) {
    return Fail(kName, error);
  }
  const core::CalibrationNote note = [&](const std::string& line, bool to_stdout) {
    if (to_stdout) std::printf("%s\n", line.c_str());
    else std::fprintf(stderr, "wavefit %s: %s\n", kName.c_str(), line.c_str());
  };
  if (!links_only.empty() &&
      !core::PlaceLinksOnlyMarkers(FLAGS_markers, observations, "", core::Observations(), links_only, options.ik,
                                   options.marker_stiffness, note, &model, &error)) {
    return Fail(kName, error);
  }
  if (!core::CalibrateAndWrite(FLAGS_markers, observations, options, FLAGS_out, note, &model, &error)) {
    return Fail(kName, error);
  }
  return 0;
}

std::vector<std::string> CalibrateSharedFlags() {
  return {"markers", "model", "markerset", "out", "scale", "link_scales", "marker_map", "start", "end", "seed"};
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
