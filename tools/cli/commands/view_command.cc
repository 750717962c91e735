// wavefit view: one self-contained HTML page showing a fit (or two) in 3D, for judging a
// trajectory by eye: the model, the measured and fitted markers, the per-frame error.

#include <gflags/gflags.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/read_file.h"
#include "core/export/view_data.h"
#include "core/fit/observations.h"
#include "core/fit/trajectory.h"
#include "core/fit/trajectory_json.h"
#include "core/io/atomic_file.h"
#include "core/io/marker_data.h"
#include "kinematics/collision_shapes.h"
#include "tools/cli/command.h"
#include "tools/cli/flags.h"

DEFINE_string(fit, "", "Folder written by wavefit fit --out=DIR.");
DEFINE_string(compare, "", "A second fit folder shown with the first (e.g. sequential beside wavelet on the same markers).");
DEFINE_double(view_rate, 0, "Frames per second in the page (every k-th capture frame); 0: every capture frame.");

#ifdef WAVEFIT_VIEWER_SCRIPT
// The page's script: three.js and tools/viewer/src bundled at build time (tools/viewer/build.mjs
// writes it into the build tree as a C++ string), so the installed program needs no other file.
namespace wavefit::tools {
extern const char kViewerScript[];
}  // namespace wavefit::tools
#endif

namespace wavefit::tools {
namespace {

namespace fs = std::filesystem;
const char kName[] = "view";

const char* ViewerScript() {
#ifdef WAVEFIT_VIEWER_SCRIPT
  return kViewerScript;
#else
  return nullptr;
#endif
}

// A path in report.json is as it was given to wavefit fit, often relative to where it ran: it is
// tried from here, then from the fit folder and each folder above it.
std::string ResolvePath(const std::string& path, const std::string& fit_dir) {
  std::error_code ec;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path, ec)) return path;
  for (fs::path dir = fs::absolute(fit_dir, ec); !dir.empty(); dir = dir.parent_path()) {
    if (fs::exists(dir / path, ec)) return (dir / path).string();
    if (dir == dir.parent_path()) break;
  }
  return path;
}

// Everything one fit folder holds, loaded and checked against the model its report names.
struct LoadedFit {
  kinematics::Model model;
  core::Observations observations;
  std::shared_ptr<const core::Trajectory> trajectory;
  std::vector<kinematics::CollisionShape> shapes;
  std::string report_text;
  std::string label;
};

bool LoadFit(const std::string& dir, LoadedFit* fit, std::string* error) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    *error = dir + ": not a folder";
    return false;
  }
  const std::string report_path = dir + "/report.json";
  if (!fs::exists(report_path, ec)) {
    *error = dir + ": no fit here (no report.json; write one with wavefit fit --out=" + dir + ")";
    return false;
  }
  if (!io::ReadTextFile(report_path, &fit->report_text, error)) return false;
  const nlohmann::json report = nlohmann::json::parse(fit->report_text, nullptr, /*allow_exceptions=*/false);
  if (report.is_discarded() || !report.is_object()) {
    *error = report_path + ": not valid JSON";
    return false;
  }
  for (const char* key : {"model_file", "markerset_file", "markers_file"}) {
    if (!report.contains(key) || !report[key].is_string() || report[key].get<std::string>().empty()) {
      *error = report_path + ": no \"" + key + "\" (not a report written by wavefit fit)";
      return false;
    }
  }
  for (const char* key : {"start_time_s", "duration_s", "frames"}) {
    if (!report.contains(key) || !report[key].is_number()) {
      *error = report_path + ": no number \"" + key + "\" (not a report written by wavefit fit)";
      return false;
    }
  }
  FLAGS_model = ResolvePath(report["model_file"].get<std::string>(), dir);
  FLAGS_markerset = ResolvePath(report["markerset_file"].get<std::string>(), dir);
  const std::string markers = ResolvePath(report["markers_file"].get<std::string>(), dir);
  if (!LoadModelFromFlags(kName, /*require_markerset=*/true, &fit->model, error)) {
    *error = report_path + ": its model: " + *error;
    return false;
  }
  if (!kinematics::LoadCollisionShapes(FLAGS_model, fit->model, &fit->shapes, error)) return false;

  const std::string coefficients = dir + "/coefficients.json";
  if (!fs::exists(coefficients, ec)) {
    *error = dir + ": no fit here (no coefficients.json)";
    return false;
  }
  if (!core::ReadTrajectoryJson(coefficients, &fit->trajectory, error)) return false;

  const double start = report["start_time_s"].get<double>(), duration = report["duration_s"].get<double>();
  const double rate = report.contains("frame_rate_hz") && report["frame_rate_hz"].is_number()
                          ? report["frame_rate_hz"].get<double>()
                          : 0.0;
  // Half a frame past the end: the window's last frame is kept whatever the rounding.
  const double end = start + duration + (rate > 0 ? 0.5 / rate : 1e-6);
  if (!LoadObservationsFromFlags(kName, markers, start, end, fit->model, &fit->observations, error)) return false;
  if (fit->observations.num_frames() != report["frames"].get<int>()) {
    *error = markers + ": " + std::to_string(fit->observations.num_frames()) + " frames from " +
             std::to_string(start) + " s, " + report_path + " says " + std::to_string(report["frames"].get<int>()) +
             ": the capture is not the one fitted";
    return false;
  }
  io::MarkerData fitted;
  const std::string fitted_path = dir + "/markers_fit.trc";
  if (!io::ReadMarkers(fitted_path, &fitted, error)) return false;
  // markers_fit.trc holds 0.01 mm; 1 mm is far below another model's differences.
  if (!core::CheckFitMatchesModel(fit->model, *fit->trajectory, fitted, fit->observations.times, 1e-3, error)) {
    // report.json does not record the fit's scale flags; the user may have to repeat them.
    *error = report_path + ": " + *error + " (a fit made with --scale or --link_scales needs them here too)";
    return false;
  }
  fit->label = report.contains("method") && report["method"].is_string() ? report["method"].get<std::string>() : "fit";
  const std::string folder = fs::path(dir).lexically_normal().filename().string();
  if (!folder.empty() && folder != fit->label) fit->label += " (" + folder + ")";
  return true;
}

int RunView(const std::vector<std::string>& args) {
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (FLAGS_fit.empty()) return Fail(kName, "--fit=DIR is required (a folder written by wavefit fit)");
  if (!(FLAGS_view_rate >= 0) || FLAGS_view_rate > 1e5) return Fail(kName, "--view_rate must be between 0 and 100000 Hz");
  if (ViewerScript() == nullptr) {
    return Fail(kName, "this wavefit was built without the viewer's script (Node.js and npm were not found when "
                       "CMake configured it; install them, e.g. with tools/setup.sh, and build again)");
  }
  std::vector<std::string> dirs = {FLAGS_fit};
  if (!FLAGS_compare.empty()) dirs.push_back(FLAGS_compare);
  std::vector<LoadedFit> loaded(dirs.size());
  std::string error;
  for (size_t i = 0; i < dirs.size(); ++i) {
    if (!LoadFit(dirs[i], &loaded[i], &error)) return Fail(kName, error);
  }
  std::vector<core::ViewFit> fits;
  for (LoadedFit& fit : loaded) {
    core::ViewFit view;
    view.label = fit.label;
    view.model = &fit.model;
    view.shapes = fit.shapes;
    view.observations = &fit.observations;
    view.trajectory = fit.trajectory.get();
    view.report_json = fit.report_text;
    fits.push_back(std::move(view));
  }
  core::ViewDataOptions options;
  options.rate = FLAGS_view_rate;
  std::string data;
  if (!core::BuildViewData(fits, options, &data, &error)) return Fail(kName, error);
  // Browsers grow slow to parse a page of hundreds of megabytes (a long capture at 120 Hz).
  const double megabytes = data.size() / 1e6;
  if (megabytes > 100) {
    std::fprintf(stderr, "wavefit view: warning: the page holds %.0f MB of data; --view_rate=30 or a shorter clip "
                 "makes it lighter\n", megabytes);
  }
  const std::string out = FLAGS_out.empty() ? FLAGS_fit + "/view.html" : FLAGS_out;
  std::string title = "wavefit view: " + loaded[0].label;
  if (loaded.size() > 1) title += " vs " + loaded[1].label;
  if (!io::WriteFileAtomically(out, core::ViewPageHtml(title, data, ViewerScript()), &error)) return Fail(kName, error);
  std::printf("%s\n", out.c_str());
  return 0;
}

WAVEFIT_REGISTER_COMMAND(view, Command{
    "view",
    "Write one offline HTML page showing a fit in 3D (model, measured and fitted markers, errors).",
    "--fit=DIR [--compare=OTHER_DIR] [--out=FILE.html] [--view_rate=HZ]",
    __FILE__,
    {"out", "marker_map", "scale", "link_scales"},
    &RunView});

}  // namespace
}  // namespace wavefit::tools
